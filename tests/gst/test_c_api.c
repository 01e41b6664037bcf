/* The public headers compile as C99 and the API works from C. */
#include <gst/poscom/poscom.h>
#include <stdio.h>
#include <string.h>

int main(void) {
  GstBuffer *b;
  GstPoscomTarget t;
  GstPoscomDetectionMeta *m;
  GstPoscomPoseMeta *p;
  gchar *line;
  int failures = 0;

  gst_init(NULL, NULL);
  b = gst_buffer_new();
  memset(&t, 0, sizeof t);
  t.id = 4;
  t.vertices_px[7][1] = 12.5;
  m = gst_buffer_add_poscom_detection_meta(b, GST_POSCOM_VIEW_RIGHT, 64, 48, &t,
                                           1, 9);
  if (gst_buffer_get_poscom_detection_meta(b) != m ||
      m->detections.targets[0].vertices_px[7][1] != 12.5)
    failures++;
  line = gst_poscom_detection_meta_to_json(m, GST_CLOCK_TIME_NONE);
  if (!strstr(line, "\"view\":\"right\"") || !strstr(line, "\"frame\":9"))
    failures++;
  g_free(line);
  p = gst_buffer_add_poscom_pose_meta(b, 9, "left-camera");
  gst_poscom_pose_meta_add_reason(p, "unmatched-left", 2);
  if (gst_poscom_pose_meta_get_reason(p, "unmatched-left") != 2)
    failures++;
  gst_buffer_unref(b);
  if (failures)
    fprintf(stderr, "%d C API checks failed\n", failures);
  return failures ? 1 : 0;
}
