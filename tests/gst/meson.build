# GStreamer element tests (filled in below).
