/* The public headers compile as C99 and the API works from C. */
#include <gst/poscom/poscom.h>
#include <stdio.h>
#include <string.h>

int main(void) {
  GstBuffer *b;
  GstPoscomTarget t;
  GstPoscomDetectionMeta *m;
  GstPoscomPoseMeta *p;
  GstPoscomPose pose;
  GstPoscomPair pair = {3, 5};
  GstPoscomStereoMeta *s;
  const gdouble rig_t[3] = {1, 2, 3}, rig_r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  guint count = 0, left = 0, right = 0;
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

  /* The accessors for bindings (the GstPoscom-1.0 typelib). */
  if (gst_poscom_detection_meta_get_detections(m) != &m->detections ||
      gst_poscom_view_detections_get_target(&m->detections, 0)->id != 4 ||
      gst_poscom_view_detections_get_target(&m->detections, 1) != NULL ||
      gst_poscom_view_detections_get_unidentified(&m->detections, 0) != NULL ||
      gst_poscom_view_detections_get_saturated(&m->detections, 0) != NULL ||
      gst_poscom_target_get_vertices_px(&t)[15] != 12.5 ||
      gst_poscom_target_get_center_px(&t) != t.center_px)
    failures++;
  memset(&pose, 0, sizeof pose);
  pose.id = 6;
  pose.position_mm[2] = 950;
  pose.rotation[8] = 1;
  pose.quaternion_wxyz[0] = 1;
  pose.vertices_mm[7][2] = 940;
  gst_poscom_pose_meta_set_poses(p, &pose, 1);
  if (gst_poscom_pose_meta_get_pose(p, 0) != &p->poses[0] ||
      gst_poscom_pose_meta_get_pose(p, 1) != NULL ||
      gst_poscom_pose_get_position_mm(&pose)[2] != 950 ||
      gst_poscom_pose_get_rotation(&pose)[8] != 1 ||
      gst_poscom_pose_get_quaternion_wxyz(&pose)[0] != 1 ||
      gst_poscom_pose_get_vertices_mm(&pose)[23] != 940 ||
      gst_poscom_pose_get_covariance(&pose) != NULL)
    failures++;
  pose.has_covariance = TRUE;
  if (gst_poscom_pose_get_covariance(&pose) != pose.covariance)
    failures++;
  if (strcmp(gst_poscom_pose_meta_get_reason_at(p, 0, &count),
             "unmatched-left") != 0 ||
      count != 2 || gst_poscom_pose_meta_get_reason_at(p, 1, NULL) != NULL ||
      gst_poscom_pose_meta_get_rig_position_mm(p) != NULL ||
      gst_poscom_pose_meta_get_rig_rotation(p) != NULL)
    failures++;
  gst_poscom_pose_meta_set_rig_pose(p, rig_t, rig_r);
  if (gst_poscom_pose_meta_get_rig_position_mm(p)[2] != 3 ||
      gst_poscom_pose_meta_get_rig_rotation(p)[8] != 1)
    failures++;
  s = gst_buffer_add_poscom_stereo_meta(b, 9, NULL, &m->detections, 100, 200,
                                        -100, &pair, 1, FALSE);
  if (gst_poscom_stereo_meta_get_view(s, GST_POSCOM_VIEW_RIGHT)->n_targets !=
          1 ||
      gst_poscom_stereo_meta_get_view(s, GST_POSCOM_VIEW_LEFT)->n_targets !=
          0 ||
      gst_poscom_stereo_meta_get_pts(s, GST_POSCOM_VIEW_LEFT) != 100 ||
      gst_poscom_stereo_meta_get_pts(s, GST_POSCOM_VIEW_RIGHT) != 200 ||
      !gst_poscom_stereo_meta_get_pair(s, 0, &left, &right) || left != 3 ||
      right != 5 || gst_poscom_stereo_meta_get_pair(s, 1, NULL, NULL))
    failures++;
  gst_buffer_unref(b);
  if (failures)
    fprintf(stderr, "%d C API checks failed\n", failures);
  return failures ? 1 : 0;
}
