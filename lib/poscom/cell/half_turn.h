// The two-stripe target looks the same after a half turn about its z axis,
// so the rig may report T_rig_target or T_rig_target * H (H = half_turn_z())
// station by station. A hand-eye solve needs one labelling throughout.
#pragma once

#include "poscom/cell/handeye_model.h"
#include "poscom/cell/station_files.h"

#include <vector>

namespace poscom {

/// T_rig_target of station i in the labelling `flip` (true: times H).
Eigen::Isometry3d labelled(const Station &s, bool flip);

/// Picks a labelling per station before any estimate exists. The rotation
/// angle and the screw translation of a relative motion are the same seen
/// from the flange and from the target (A_i^-1 A_j = X B_i^-1 B_j X^-1), and
/// a half turn of one station changes them (by tens of degrees for tilted
/// stations), so each pair of stations says whether the two share a
/// labelling. Station 0 starts as the reference, then each station takes the
/// labelling most pairs agree with (a few sweeps; pair costs are capped so
/// that an outlier station cannot outvote). Result: flip per station.
std::vector<bool> initial_half_turns(HandEyeSetup setup,
                                     const std::vector<Station> &stations);

} // namespace poscom
