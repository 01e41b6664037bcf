#include "gstposcompublishtopics.h"

#include "gstposcomcommon.h"
#include "gstposcompublishconnection.h"
#include "poscom/core/json_lines.h"

#include <nlohmann/json.hpp>

namespace poscom::gstelement {

namespace {

// The frame's line with only target k, without "reasons" (they are about
// the frame): every other field of the shared writer stays as it is.
std::string target_line(const nlohmann::json &frame, size_t k) {
  nlohmann::json one = frame;
  one["targets"] = nlohmann::json::array({frame.at("targets").at(k)});
  one.erase("reasons");
  return one.dump();
}

void publish_targets(GstPoscomPublishState *st, const std::string &line) {
  const nlohmann::json frame = nlohmann::json::parse(line);
  const auto targets = frame.find("targets");
  if (targets == frame.end() || !targets->is_array())
    return;
  for (size_t k = 0; k < targets->size(); ++k)
    st->client->enqueue(st->target_prefix +
                            std::to_string((*targets)[k].at("id").get<int>()),
                        target_line(frame, k), true);
}

} // namespace

std::string default_topic(const gchar *rig) {
  return "poscom/" + str_or(rig) + "/poses";
}

void read_topics(GstPoscomPublish *self, GstPoscomPublishState *st) {
  GST_OBJECT_LOCK(self);
  const std::string rig = str_or(self->rig);
  st->topic = self->topic ? self->topic : default_topic(self->rig);
  st->retain_targets = self->retain_targets;
  GST_OBJECT_UNLOCK(self);
  st->target_prefix = "poscom/" + rig + "/targets/";
  st->rig = rig;
  st->rig_checked = nullptr;
  if (const std::string why = rig_name_problem(rig); !why.empty())
    throw MqttConfigError(why);
  MqttPublisher::check_topic(st->topic);
  if (st->retain_targets)
    MqttPublisher::check_topic(st->target_prefix + "0");
}

void enqueue_frame(GstPoscomPublishState *st, std::string line,
                   bool has_poses) {
  if (st->retain_targets && has_poses)
    publish_targets(st, line);
  st->client->enqueue(st->topic, std::move(line), false);
}

} // namespace poscom::gstelement
