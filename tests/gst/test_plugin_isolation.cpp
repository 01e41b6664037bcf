// The GStreamer tests load our plugin and the GStreamer plugins listed in
// tests/gst/meson.build, nothing else: a cell PC with plugins-bad, -opencv
// or libav installed must run the same suite (their plugins load libraries
// such as fontconfig or OpenNI2 whose leaks stop a sanitizer run).
#include "gst_fixture.h"

#include <set>
#include <sstream>

using namespace poscom::test;

namespace {

std::set<std::string> listed_plugin_files() {
  std::set<std::string> files = {"libgstposcom.so"};
  std::istringstream in(env_or("POSCOM_TEST_PLUGINS", ""));
  for (std::string name; in >> name;)
    files.insert("libgst" + name + ".so");
  return files;
}

} // namespace

TEST(PluginIsolation, RegistryHoldsExactlyTheListedPlugins) {
  gst_setup();
  const std::set<std::string> expected = listed_plugin_files();
  ASSERT_GT(expected.size(), 1u) << "POSCOM_TEST_PLUGINS is not set";
  const std::string ours = build_dir() + "/plugins/";
  const std::string linked = build_dir() + "/tests/gst/plugins/";

  std::set<std::string> loaded;
  GList *plugins = gst_registry_get_plugin_list(gst_registry_get());
  for (GList *l = plugins; l; l = l->next) {
    const gchar *file = gst_plugin_get_filename(GST_PLUGIN(l->data));
    if (!file) // static plugins of the core ("staticelements")
      continue;
    const std::string path = file;
    EXPECT_TRUE(path.rfind(ours, 0) == 0 || path.rfind(linked, 0) == 0)
        << path << ": loaded from outside the test plugin folders";
    loaded.insert(path.substr(path.find_last_of('/') + 1));
  }
  gst_plugin_list_free(plugins);
  EXPECT_EQ(loaded, expected);
}

TEST(PluginIsolation, ElementsOfOtherPluginsAreAbsent) {
  gst_setup();
  // In gstreamer1.0-plugins-bad, -opencv and -libav; never in the suite.
  for (const char *name :
       {"cvsmooth", "avdec_h264", "openni2src", "fakevideosink", "x264enc"}) {
    GstElementFactory *f = gst_element_factory_find(name);
    EXPECT_EQ(f, nullptr) << name << " is loaded";
    if (f)
      gst_object_unref(f);
  }
}
