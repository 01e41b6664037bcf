// The pairing of poscomstereo: which two buffers of the left and right
// views form a pair (capture times within the tolerance), which frames are
// dropped and why, the gaps and stalls of live views, a view that ends, and
// the counters all this keeps. Runs in the aggregation thread; the counters
// are read under the object lock. No picture in here.
#pragma once

#include "gstposcomstereo.h"

GST_DEBUG_CATEGORY_EXTERN(gst_poscom_stereo_debug);

namespace poscom::gstelement {

/// What the aggregation thread does next: return `flow` without output, or
/// output the heads of the views in use (both: a pair with capture times
/// `delta` apart, left minus right; one: the other view has ended).
struct StereoChoice {
  bool output = false;
  GstFlowReturn flow = GST_FLOW_OK;
  bool use_left = false, use_right = false;
  GstClockTimeDiff delta = 0;
};

/// Looks at the heads of both views (gaps taken and counted, frames without
/// a partner dropped and counted, a view that ended handled as
/// on-view-end says) and chooses what to do; `timeout`: the aggregator's
/// (live: the latency has passed).
StereoChoice choose_stereo_pair(GstPoscomStereo *self, gboolean timeout);

/// Counts the output the last choice made (a pair or a single frame) and
/// posts that a stalled view delivers again; returns the output's frame
/// number (pairs and single frames before it).
guint64 count_stereo_output(GstPoscomStereo *self, bool pair,
                            GstClockTimeDiff delta);

/// Live: the earliest running time at the heads of the views (a frame
/// waits for its partner until then plus the latency), or none.
GstClockTime earliest_head_time(GstPoscomStereo *self);

/// Counters to 0 and the pairing state to a fresh stream (as at start).
void reset_stereo_pairing(GstPoscomStereo *self);

} // namespace poscom::gstelement
