// What poscomlocate runs: the locator of one configuration, built from the
// element's properties (calibration, catalog, world map, reference or
// hand-eye result, limits). The element (gstposcomlocate.cpp) holds the
// GStreamer side.
#pragma once

#include "gstposcomcommon.h"
#include "gstposcomlocate.h"
#include "poscom/stereo/locator.h"

#include <memory>

namespace poscom::gstelement {

/// Throws (poscom::Error, std::invalid_argument) with a message naming the
/// property or file that cannot be used.
std::shared_ptr<const poscom::Locator> build_locator(GstPoscomLocate *self);

} // namespace poscom::gstelement
