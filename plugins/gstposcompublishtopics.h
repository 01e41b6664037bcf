// What poscompublish publishes where: the topics from the rig and topic
// properties (checked at start), each frame's line on the frame topic and,
// with retain-targets, each target's line retained on its own topic.
#pragma once

#include "gstposcompublish.h"

#include <string>

namespace poscom::gstelement {

/// The frame topic when the topic property is NULL: poscom/<rig>/poses.
std::string default_topic(const gchar *rig);

/// READY -> PAUSED: the topics and retain-targets into `st`; throws
/// MqttConfigError for a bad rig name or topic.
void read_topics(GstPoscomPublish *self, GstPoscomPublishState *st);

/// Queues the JSON line of one frame on the frame topic and, with
/// retain-targets and poses in the frame, the line of each target,
/// retained, on poscom/<rig>/targets/<id>.
void enqueue_frame(GstPoscomPublishState *st, std::string line, bool has_poses);

} // namespace poscom::gstelement
