// Where a detector's image lies in its camera's frame. The tracker detects
// cv::Mat views of regions of a frame; what belongs to the frame rather
// than to the view (the lens's centre, radial_term.h) is placed by this.
#pragma once

namespace poscom {

struct FramePlacement {
  int origin_x = 0, origin_y = 0; // the view's pixel (0, 0) in the frame
  int width = 0, height = 0;      // the frame's size
};

} // namespace poscom
