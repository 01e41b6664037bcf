#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>

G_BEGIN_DECLS

#define GST_TYPE_POSCOM_PUBLISH (gst_poscom_publish_get_type())
G_DECLARE_FINAL_TYPE(GstPoscomPublish, gst_poscom_publish, GST, POSCOM_PUBLISH,
                     GstBaseTransform)

/** What a setup mistake (unresolvable host, refused credentials, unreadable
 * TLS file, bad topic) does. */
typedef enum {
  GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_ERROR = 0,
  GST_POSCOM_PUBLISH_ON_CONFIG_ERROR_WARNING = 1,
} GstPoscomPublishOnConfigError;

#define GST_TYPE_POSCOM_PUBLISH_ON_CONFIG_ERROR                                \
  (gst_poscom_publish_on_config_error_get_type())
GType gst_poscom_publish_on_config_error_get_type(void);

typedef struct _GstPoscomPublishState GstPoscomPublishState;

struct _GstPoscomPublish {
  GstBaseTransform parent;

  /* properties, under the object lock */
  gchar *host;
  gint port;
  gchar *rig;
  gchar *topic; /* NULL: poscom/<rig>/poses */
  gboolean retain_targets;
  guint qos;
  gchar *client_id;
  gchar *username;
  gchar *password;
  gchar *tls_ca_file;
  gchar *tls_cert_file;
  gchar *tls_key_file;
  guint keepalive_s;
  guint reconnect_delay_max_s;
  guint max_queue;
  guint flush_timeout_ms;
  GstPoscomPublishOnConfigError on_config_error;

  /* frames that carried no pose meta, under the object lock */
  guint64 skipped;

  /* set from libmosquitto's thread after a fatal refusal */
  gint failed;

  /* C++ state (the MQTT client), created in start, deleted in stop */
  GstPoscomPublishState *state;
};

GST_ELEMENT_REGISTER_DECLARE(poscompublish);

G_END_DECLS
