#include "gstposcomlocateengine.h"

#include "poscom/cell/handeye_result.h"
#include "poscom/core/json_lines.h"
#include "poscom/core/reference_frame.h"

#include <stdexcept>

namespace poscom::gstelement {

namespace {

// "4" -> "target:4"; the named frames pass as they are.
std::string normalise_reference(const std::string &ref) {
  return poscom::to_string(poscom::parse_reference_frame(ref));
}

} // namespace

std::shared_ptr<const poscom::Locator> build_locator(GstPoscomLocate *self) {
  const std::string calib = locked_string(GST_OBJECT(self), &self->calibration);
  const std::string catalog = locked_string(GST_OBJECT(self), &self->catalog);
  const std::string map = locked_string(GST_OBJECT(self), &self->world_map);
  const std::string ref = locked_string(GST_OBJECT(self), &self->reference);
  poscom::LocatorOptions opts;
  GST_OBJECT_LOCK(self);
  const std::string rig = self->rig ? self->rig : "";
  GST_OBJECT_UNLOCK(self);
  // Checked here, with the other files and names: a rig name that cannot
  // be a topic level stops the start with a message, not the broker later.
  if (!rig.empty() && !poscom::rig_name_problem(rig).empty())
    throw std::invalid_argument(poscom::rig_name_problem(rig));
  GST_OBJECT_LOCK(self);
  opts.max_rms_mm = self->max_rms_mm;
  opts.max_reprojection_px = self->max_reprojection_px;
  GST_OBJECT_UNLOCK(self);
  const std::string handeye = locked_string(GST_OBJECT(self), &self->handeye);
  if (handeye.empty() && ref == "base")
    throw std::invalid_argument("reference 'base' needs the handeye property "
                                "(an eye-to-hand result of poscom-handeye)");
  if (handeye.empty()) {
    opts.reference = normalise_reference(ref);
  } else {
    if (!ref.empty() && ref != "base")
      throw std::invalid_argument("handeye gives poses in the robot base: "
                                  "leave reference empty or set it to base");
    poscom::locate_in_base(opts, poscom::load_handeye_result(handeye), handeye);
  }
  auto model = load_calibration(calib.c_str(), "calibration");
  poscom::Catalog cat = catalog_or_default(catalog.c_str());
  if (!map.empty()) {
    const poscom::TargetGeometry geometry =
        cat.empty() ? poscom::TargetGeometry{} : cat.entries()[0].geometry;
    opts.world_map = poscom::load_world_map(map, geometry);
  }
  return std::make_shared<const poscom::Locator>(std::move(model),
                                                 std::move(cat), opts);
}

} // namespace poscom::gstelement
