// The Python module `swell` (pybind11): swell's render, devices, compare and denoiser from
// Python, with the type stubs in swell.pyi.
//
// A render from Python is the command line's render: its keywords are the options of `swell
// render` (every row of render/settings_table.h and the command-line-only options), read by the
// command line's own parser (app/cli.h) from the arguments they spell, so that a value is checked,
// and refused with the same message, exactly as on the command line; the steps after that are the
// command line's too (app/render_steps.h).
//
// Threads: the GIL is released while a render runs. The render runs on a thread of its own while
// the calling thread waits, polling Python's signals every 50 ms, so that Ctrl-C
// (KeyboardInterrupt) stops it after the batch in flight; the progress callable is called on the
// calling thread. Nothing is global: each Scene keeps the devices and programs it rendered with,
// and renders of one Scene take turns (a lock), so two threads render two scenes side by side.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "app/cli.h"
#include "app/render_steps.h"
#include "cl/device.h"
#include "core/error.h"
#include "core/output_file.h"
#include "image/compare.h"
#include "image/denoise.h"
#include "image/image_io.h"
#include "render/aov_output.h"
#include "render/split_render.h"

namespace py = pybind11;
using namespace swell;

namespace {

// swell.SceneError: a scene file (or a file it names) that cannot be read. A subclass of
// ValueError, which every other bad input raises.
py::object g_scene_error;
// swell.RenderInterrupted: the KeyboardInterrupt a stopped render raises, with .render.
py::object g_render_interrupted;

struct ValueErrorFrom : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct SceneErrorFrom : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The command-line options Python cannot take: what they do is Render's (write, stats) or is a
// file the module does not write.
const std::map<std::string, std::string>& unavailable_options() {
  static const std::map<std::string, std::string> m = {
      {"output", "call Render.write(path)"},
      {"stats_json", "read Render.stats"},
      {"snapshot", "render at each spp instead"},
      {"snapshot_spp", "render at each spp instead"},
      {"quiet", "the module prints no progress"},
      {"aov_files", "Render.aovs holds them, and Render.write(x.exr) writes them as layers"},
      {"aov", "the keyword is aovs=, e.g. aovs=(\"albedo\", \"normal\")"},
      {"help", "see help(swell.render)"}};
  return m;
}

// The render subcommand's options, by keyword (the long flag without "--", '-' as '_'), and
// whether each is a flag (takes no value).
struct Keyword {
  std::string flag;
  bool is_flag = false;
};
std::map<std::string, Keyword> render_keywords() {
  CommandLine cli;
  std::map<std::string, Keyword> out;
  for (const CLI::Option* o : cli.render->get_options()) {
    if (o->get_lnames().empty()) continue;  // the positional scene
    std::string name = o->get_lnames().front();
    std::string key = name;
    for (char& c : key) c = c == '-' ? '_' : c;
    out[key] = {"--" + name, o->get_expected_min() == 0};
  }
  return out;
}

// A keyword's value as the command line spells it: "64", "cosine", "0,1,2", "0.5".
std::string argument_text(const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::tuple>(v) || py::isinstance<py::list>(v)) {
    std::string s;
    for (const py::handle& x : v) s += (s.empty() ? "" : ",") + argument_text(x);
    return s;
  }
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  return py::str(v).cast<std::string>();
}

// The arguments of `swell render <scene> ...` that these keywords spell.
std::vector<std::string> render_arguments(const std::string& scene, const py::kwargs& kwargs) {
  static const std::map<std::string, Keyword> keywords = render_keywords();
  std::vector<std::string> args = {"swell", "render", scene};
  for (const auto& [k, v] : kwargs) {
    const std::string key = k.cast<std::string>();
    if (key == "__aov") {  // aovs=, which render() spells as --aov
      args.push_back("--aov");
      args.push_back(v.cast<std::string>());
      continue;
    }
    auto u = unavailable_options().find(key);
    if (u != unavailable_options().end()) {
      throw ValueErrorFrom("render(): " + key + " is not available from Python: " + u->second);
    }
    auto it = keywords.find(key);
    if (it == keywords.end()) {
      throw py::type_error("render() got an unexpected keyword argument '" + key +
                           "' (the keywords are swell render's options; see help(swell.render))");
    }
    if (v.is_none()) continue;  // the default
    const Keyword& kw = it->second;
    if (kw.is_flag) {
      if (py::isinstance<py::bool_>(v)) {
        if (v.cast<bool>()) args.push_back(kw.flag);
      } else {
        args.push_back(kw.flag + "=" + argument_text(v));  // refused as on the command line
      }
    } else {
      args.push_back(kw.flag);
      args.push_back(argument_text(v));
    }
  }
  return args;
}

// The command line's parse of these arguments: the options, or ValueError with its message.
void parse_render_options(CommandLine& cli, const std::vector<std::string>& args) {
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  try {
    cli.app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    throw ValueErrorFrom(e.what());
  }
  try {
    cli.finish();
  } catch (const Error& e) {
    throw ValueErrorFrom(e.what());
  }
}

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// An H x W x 3 float32 array (row 0 the top) holding a copy of `rgb`.
py::array_t<float> image_array(int width, int height, const std::vector<float>& rgb) {
  py::array_t<float> a({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width),
                        static_cast<py::ssize_t>(3)});
  std::memcpy(a.mutable_data(), rgb.data(), rgb.size() * sizeof(float));
  return a;
}

// An image from Python: a path, a Render, or an H x W x C array (float, row 0 the top).
Image image_from(const py::object& o, const char* what);

// --- Scene -----------------------------------------------------------------------------------

// What a render needs besides its settings, for one choice of the options that change it (the
// devices, build options, BVH and environment): built once and kept by the Scene.
struct Prepared {
  SceneFile file;  // with the options' environment
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Bvh> bvh;
  std::vector<DeviceInfo> infos;
  OpenDevices devices;
};

class PyScene {
 public:
  explicit PyScene(const std::string& path) : path_(path) {
    try {
      file_ = read_scene_file(path);
      RenderOptions options;
      options.scene = path;
      // Loaded now, so that a bad OBJ, MTL or texture raises SceneError here; kept for renders
      // without environment options.
      default_scene_ = std::make_unique<Scene>(load_scene_reporting(file_, options, true));
    } catch (const Error& e) {
      throw SceneErrorFrom(e.what());
    }
  }
  const std::string& path() const { return path_; }
  const Scene& scene() const { return *default_scene_; }

  // The prepared render for these options (kept under `key`); called with the render lock held.
  Prepared& prepare(const RenderOptions& options, const std::string& key) {
    auto it = prepared_.find(key);
    if (it != prepared_.end()) return *it->second;
    auto p = std::make_unique<Prepared>();
    p->file = file_;
    apply_environment_options(p->file, options);
    try {
      p->scene = options.environment || options.environment_strength
                     ? std::make_unique<Scene>(load_scene_reporting(p->file, options, true))
                     : std::make_unique<Scene>(*default_scene_);
    } catch (const Error& e) {
      throw SceneErrorFrom(e.what());
    }
    p->infos = select_devices(options.device);
    p->bvh = std::make_unique<Bvh>(build_bvh(p->scene->triangles, bvh_options(options)));
    p->devices = open_devices(p->infos, *p->scene, *p->bvh, options.cl_options);
    return *prepared_.emplace(key, std::move(p)).first->second;
  }
  std::mutex& render_lock() { return render_lock_; }

 private:
  std::string path_;
  SceneFile file_;
  std::unique_ptr<Scene> default_scene_;
  std::map<std::string, std::unique_ptr<Prepared>> prepared_;
  std::mutex render_lock_;
};

// --- Render ----------------------------------------------------------------------------------

struct PyRender {
  int width = 0, height = 0;
  std::vector<float> rgb;
  Film film;  // with its AOV sums, for the EXR layers of write()
  AovSet aov_set;
  py::array_t<float> image;
  py::dict aovs;
  py::object stats;
  py::object denoised = py::none();
  std::optional<DenoisedImage> denoised_image;
  bool complete = false;
  double spp_done = 0.0;

  void write(const std::string& path) const {
    try {
      check_output_path("write", path);
      write_image(path, aov_set.any() && takes_aov_layers(path)
                            ? image_with_aov_layers(film, aov_set)
                            : Image{width, height, 3, rgb});
      if (denoised_image) write_image(denoised_path(path), denoised_image->image);
    } catch (const Error& e) {
      throw ValueErrorFrom(e.what());
    }
  }
};

Image image_from(const py::object& o, const char* what) {
  if (py::isinstance<PyRender>(o)) {
    const PyRender& r = o.cast<const PyRender&>();
    return Image{r.width, r.height, 3, r.rgb, {"R", "G", "B"}};
  }
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(o));
    try {
      return read_image(path);
    } catch (const Error& e) {
      throw ValueErrorFrom(e.what());
    }
  }
  py::array_t<float, py::array::c_style | py::array::forcecast> a =
      py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || (a.ndim() != 3 && a.ndim() != 2)) {
    throw ValueErrorFrom(std::string(what) +
                         ": expected a path, a Render or an H x W x C float array");
  }
  Image image;
  image.height = static_cast<int>(a.shape(0));
  image.width = static_cast<int>(a.shape(1));
  image.channels = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
  if (image.channels < 1 || image.channels > 4) {
    throw ValueErrorFrom(std::string(what) + ": an image has 1 to 4 channels, not " +
                         std::to_string(image.channels));
  }
  static const char* names[] = {"R", "G", "B", "A"};
  for (int c = 0; c < image.channels; ++c) image.channel_names.push_back(names[c]);
  if (image.channels == 4) image.alpha_channel = 3;
  image.pixels.assign(a.data(), a.data() + a.size());
  return image;
}

// Progress and stop between the render's thread and the caller's.
struct RenderShared {
  std::mutex mutex;
  std::condition_variable done_cv;
  bool done = false;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> samples_done{0};
  std::atomic<double> elapsed{0.0};
};

py::object make_render(Rendered& r, const RenderSettings& settings, uint64_t pixels) {
  auto out = std::make_unique<PyRender>();
  out->width = settings.width;
  out->height = settings.height;
  out->rgb = r.result.film.mean_rgb();
  out->image = image_array(settings.width, settings.height, out->rgb);
  if (settings.aovs.any()) {
    const AovImages a = r.result.film.aov_images(settings.aovs);
    if (settings.aovs.has(Aov::albedo)) {
      out->aovs["albedo"] = image_array(settings.width, settings.height, a.albedo);
    }
    if (settings.aovs.has(Aov::normal)) {
      out->aovs["normal"] = image_array(settings.width, settings.height, a.normal);
    }
    if (settings.aovs.has(Aov::depth)) {
      py::array_t<float> depth(
          {static_cast<py::ssize_t>(settings.height), static_cast<py::ssize_t>(settings.width)});
      std::memcpy(depth.mutable_data(), a.depth.data(), a.depth.size() * sizeof(float));
      out->aovs["depth"] = depth;
    }
  }
  out->aov_set = settings.aovs;
  out->complete = r.result.complete;
  out->spp_done = static_cast<double>(r.result.film.total_samples()) / static_cast<double>(pixels);
  nlohmann::json stats = r.stats;
  stats["settings"] = settings_to_json(settings);
  if (settings.denoise) {
    out->denoised_image = denoise_render(r.result.film, settings, "denoise");
    stats["denoise"] = out->denoised_image->to_json();
    out->denoised = image_array(settings.width, settings.height, out->denoised_image->image.pixels);
  }
  out->stats = json_to_python(stats);
  out->film = std::move(r.result.film);
  return py::cast(std::move(out));
}

// Where an installed pyoidn is, for the denoiser (image/denoise.h): the folder holding the
// package, as this Python finds it.
std::vector<std::filesystem::path> pyoidn_dirs() {
  std::vector<std::filesystem::path> dirs;
  try {
    py::object spec = py::module_::import("importlib.util").attr("find_spec")("pyoidn");
    if (!spec.is_none() && !spec.attr("submodule_search_locations").is_none()) {
      for (const py::handle& loc : spec.attr("submodule_search_locations")) {
        dirs.push_back(std::filesystem::path(loc.cast<std::string>()).parent_path());
      }
    }
  } catch (const py::error_already_set&) {
    // A broken pyoidn is as good as none: the search goes on elsewhere.
  }
  return dirs;
}

// The keyword that changes what a Scene sets up for a render (devices, programs, BVH,
// environment), as the command line spells them.
std::string prepared_key(const RenderOptions& options, const py::kwargs& kwargs) {
  std::string key =
      options.device + "\n" + options.cl_options + "\n" + (options.spatial_splits ? "sbvh" : "bvh");
  for (const char* k : {"environment", "environment_strength"}) {
    if (kwargs.contains(k) && !kwargs[k].is_none())
      key += std::string("\n") + argument_text(kwargs[k]);
  }
  return key;
}

// Raises the pending Python error of a render (a KeyboardInterrupt, or what the progress
// callable raised) with the render made so far attached as .render.
[[noreturn]] void raise_with_render(py::error_already_set& pending, py::object render,
                                    const PyRender& r, int spp) {
  if (pending.matches(PyExc_KeyboardInterrupt)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "render interrupted after %.2f of %d samples per pixel; the partial render is "
                  "the exception's .render",
                  r.spp_done, spp);
    py::object e = g_render_interrupted(text);
    e.attr("render") = render;
    PyErr_SetObject(g_render_interrupted.ptr(), e.ptr());
    throw py::error_already_set();
  }
  try {
    pending.value().attr("render") = render;
  } catch (const py::error_already_set&) {
    // An exception that takes no attributes is raised as it is.
  }
  throw pending;
}

py::object render(PyScene& scene, const py::kwargs& kwargs) {
  py::object progress = py::none();
  py::kwargs options_kwargs;
  for (const auto& [k, v] : kwargs) {
    const std::string key = k.cast<std::string>();
    if (key == "progress") {
      progress = py::reinterpret_borrow<py::object>(v);
    } else if (key == "aovs") {
      // The row of --aov (render/settings_table.h): ("albedo", "normal") is --aov albedo,normal.
      if (!v.is_none()) {
        const std::string text = argument_text(v);
        options_kwargs["__aov"] = py::str(text.empty() ? "none" : text);
      }
    } else {
      options_kwargs[k] = v;
    }
  }
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    throw py::type_error("render(): progress must be callable as progress(done_spp, spp, seconds)");
  }
  CommandLine cli;
  parse_render_options(cli, render_arguments(scene.path(), options_kwargs));
  const RenderOptions& options = cli.render_options;
  const std::string key = prepared_key(options, options_kwargs);
  const bool wants_denoise = options.settings.denoise.value_or(false);
  const std::vector<std::filesystem::path> oidn_dirs =
      wants_denoise ? pyoidn_dirs() : std::vector<std::filesystem::path>{};

  RenderShared shared;
  std::optional<Rendered> rendered;
  RenderSettings settings;
  uint64_t pixels = 1;
  std::exception_ptr failure;
  std::optional<py::error_already_set> pending;  // a Python error raised while rendering
  {
    py::gil_scoped_release release;
    std::unique_lock<std::mutex> lock(scene.render_lock());
    try {
      check_seconds(options);
      Prepared& p = scene.prepare(options, key);
      settings = resolve_settings(p.file, options);
      if (settings.denoise) load_denoiser("denoise", oidn_dirs);
      warn_unreachable_lights(*p.scene, settings);
      const Camera camera = resolve_camera(p.file, *p.scene, options, settings, true);
      pixels = static_cast<uint64_t>(settings.width) * settings.height;
      RenderControl control;
      control.on_progress = [&shared](uint64_t done, uint64_t, double elapsed) {
        shared.samples_done = done;
        shared.elapsed = elapsed;
      };
      control.stop_requested = [&shared] { return shared.stop.load(); };
      control.time_limit_s = options.time_limit_s;
      control.device_memory_limit = options.device_memory_mib << 20;
      // checkpoint= and resume=, as --checkpoint and --resume (render_command.cpp, render_here).
      std::optional<Checkpoint> resume;
      if (!options.resume.empty()) resume = read_checkpoint(options.resume);
      nlohmann::json identity;
      if (resume || !options.checkpoint.empty())
        identity = render_identity(settings, camera, *p.scene);
      if (resume) check_resume(*resume, identity, options, settings, pixels);
      if (!options.checkpoint.empty()) {
        check_output_file("checkpoint", options.checkpoint);
        control.checkpoint_interval_s = options.checkpoint_interval_s;
        control.on_checkpoint = [&options, &identity](const FilmPrefix& f) {
          write_checkpoint(options.checkpoint, identity, f.samples_done, f.film, f.sums);
        };
      }
      control.host_bytes =
          pixels * host_bytes_per_pixel(p.infos.size(), !options.checkpoint.empty(),
                                        !options.checkpoint.empty(), settings.aovs.any());
      std::thread worker([&] {
        try {
          rendered = render_in_process(p.devices, settings, camera, control, resume, options);
          // The finished (or stopped) render's checkpoint, as the command line writes it.
          if (!options.checkpoint.empty()) {
            write_checkpoint(options.checkpoint, identity, rendered->result.film.total_samples(),
                             rendered->result.film, rendered->sums);
          }
        } catch (...) {
          failure = std::current_exception();
        }
        std::lock_guard<std::mutex> g(shared.mutex);
        shared.done = true;
        shared.done_cv.notify_all();
      });
      // The caller's thread: Python's signals and the progress callable, every 50 ms.
      for (;;) {
        {
          std::unique_lock<std::mutex> g(shared.mutex);
          if (shared.done_cv.wait_for(g, std::chrono::milliseconds(50),
                                      [&] { return shared.done; })) {
            break;
          }
        }
        py::gil_scoped_acquire acquire;
        if (pending) continue;
        if (PyErr_CheckSignals() != 0) {
          pending.emplace();
          shared.stop = true;
        } else if (!progress.is_none()) {
          try {
            progress(static_cast<double>(shared.samples_done.load()) / pixels, settings.spp,
                     shared.elapsed.load());
          } catch (py::error_already_set& e) {
            pending.emplace(std::move(e));
            shared.stop = true;
          }
        }
      }
      worker.join();
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (!progress.is_none() && !pending) {
    try {
      progress(static_cast<double>(rendered->result.film.total_samples()) / pixels, settings.spp,
               shared.elapsed.load());
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
    }
  }
  py::object out = make_render(*rendered, settings, pixels);
  if (pending) raise_with_render(*pending, out, out.cast<const PyRender&>(), settings.spp);
  return out;
}

py::array_t<float> py_denoise(const py::object& image, const py::object& albedo,
                              const py::object& normal) {
  auto rgb = [](const py::object& o, const char* what) {
    Image i = image_from(o, what);
    if (i.channels != 3) {
      throw ValueErrorFrom(std::string("denoise(): the ") + what + " image has " +
                           std::to_string(i.channels) + " channels, not 3");
    }
    return i;
  };
  const Image color = rgb(image, "colour");
  std::optional<Image> a, n;
  if (!albedo.is_none()) a = rgb(albedo, "albedo");
  if (!normal.is_none()) n = rgb(normal, "normal");
  const std::vector<std::filesystem::path> dirs = pyoidn_dirs();
  DenoisedImage d;
  {
    py::gil_scoped_release release;
    load_denoiser("denoise()", dirs);
    d = denoise_image(color, a ? &*a : nullptr, n ? &*n : nullptr, "denoise()");
  }
  return image_array(color.width, color.height, d.image.pixels);
}

py::list py_devices() {
  py::list out;
  for (const DeviceInfo& d : list_devices()) {
    py::dict row;
    row["index"] = d.index;
    row["name"] = d.name;
    row["platform"] = d.platform_name;
    row["vendor"] = d.vendor;
    row["type"] = d.type;
    row["compute_units"] = d.compute_units;
    row["global_memory"] = d.global_memory;
    row["max_allocation"] = d.max_allocation;
    row["max_work_group_size"] = d.max_work_group_size;
    row["opencl_c_version"] = d.opencl_c_version;
    row["driver_version"] = d.driver_version;
    out.append(row);
  }
  return out;
}

py::object py_compare(const py::object& test, const py::object& reference, int block) {
  if (block < 1)
    throw ValueErrorFrom("compare(): block must be at least 1 (got " + std::to_string(block) + ")");
  const Image t = image_from(test, "test");
  const Image r = image_from(reference, "reference");
  try {
    return json_to_python(comparison_to_json(compare_images(t, r, block)));
  } catch (const Error& e) {
    throw ValueErrorFrom(e.what());
  }
}

std::string fspath(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

}  // namespace

PYBIND11_MODULE(swell, m) {
  m.doc() =
      "swell: an OpenCL wavefront path tracer.\n\n"
      "    scene = swell.load_scene('scenes/cornell-box/scene.json')\n"
      "    r = swell.render(scene, spp=64, width=256, height=256, lights='mis')\n"
      "    r.image            # H x W x 3 float32, linear, row 0 the top\n"
      "    r.write('out/cbox.exr')\n"
      "    swell.compare(r, 'reference.exr')['relmse_mean']\n";
  m.attr("__version__") = "0.1.0";
  g_scene_error = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("swell.SceneError",
                                "A scene file, or a file it names, that cannot be read or is "
                                "wrong; the message is the command line's.",
                                PyExc_ValueError, nullptr));
  m.attr("SceneError") = g_scene_error;
  g_render_interrupted = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "swell.RenderInterrupted",
      "KeyboardInterrupt raised by a render stopped by Ctrl-C (after the batch in flight); its "
      ".render holds the samples done.",
      PyExc_KeyboardInterrupt, nullptr));
  m.attr("RenderInterrupted") = g_render_interrupted;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneErrorFrom& e) {
      PyErr_SetString(g_scene_error.ptr(), e.what());
    } catch (const ValueErrorFrom& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const cl::Error& e) {
      PyErr_SetString(PyExc_RuntimeError,
                      ("OpenCL error: " + cl_error_name(e.err()) + " in " + e.what()).c_str());
    }
  });

  py::class_<PyScene>(m, "Scene",
                      "A scene loaded once (swell.load_scene) and rendered any number of times; it "
                      "keeps the devices and programs of its renders, which take turns.")
      .def_property_readonly("path", &PyScene::path, "The scene file")
      .def_property_readonly(
          "triangles", [](const PyScene& s) { return s.scene().triangles.size(); },
          "Number of triangles")
      .def_property_readonly(
          "materials", [](const PyScene& s) { return s.scene().materials.size(); },
          "Number of materials")
      .def_property_readonly(
          "emissive_triangles",
          [](const PyScene& s) { return s.scene().emissive_triangle_count(); },
          "Number of emissive triangles")
      .def("__repr__", [](const PyScene& s) {
        return "<swell.Scene '" + s.path() + "': " + std::to_string(s.scene().triangles.size()) +
               " triangles>";
      });

  py::class_<PyRender>(m, "Render", "The result of swell.render.")
      .def_readonly("image", &PyRender::image,
                    "The estimate: H x W x 3 float32 linear radiance, row 0 the top")
      .def_readonly("aovs", &PyRender::aovs, "The AOVs asked for with aovs=, by name")
      .def_readonly("stats", &PyRender::stats,
                    "The statistics, as `swell render --stats-json` writes them")
      .def_readonly("denoised", &PyRender::denoised,
                    "With denoise=True: the image denoised by Open Image Denoise; else None")
      .def_readonly("complete", &PyRender::complete,
                    "False when stopped early (KeyboardInterrupt, time_limit)")
      .def_readonly("spp", &PyRender::spp_done, "Samples per pixel done (mean over pixels)")
      .def_readonly("width", &PyRender::width)
      .def_readonly("height", &PyRender::height)
      .def(
          "write",
          [](const PyRender& r, const py::object& path) {
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            r.write(p);
          },
          py::arg("path"),
          "Writes the image as `swell render -o path` does (.exr linear float, .png 8-bit sRGB), "
          "and with denoise=True the denoised one beside it as x.denoised.exr / .png.")
      .def("__repr__", [](const PyRender& r) {
        return "<swell.Render " + std::to_string(r.width) + "x" + std::to_string(r.height) + ", " +
               std::to_string(r.spp_done) + " spp" + (r.complete ? "" : ", stopped early") + ">";
      });

  m.def("devices", &py_devices,
        "Every OpenCL device, as `swell devices` lists them: a list of dicts (index, name, "
        "platform, vendor, type, compute_units, global_memory, ...).");
  m.def(
      "load_scene",
      [](const py::object& path) {
        const std::string p = fspath(path);
        py::gil_scoped_release release;
        return std::make_unique<PyScene>(p);
      },
      py::arg("path"),
      "Reads a scene (a JSON scene file or an OBJ file) with its meshes, materials and textures. "
      "Raises swell.SceneError with the command line's message when it cannot.");
  m.def("render", &render, py::arg("scene"),
        "render(scene, *, spp=64, width=512, height=512, device=None, seed=0, sampler='sobol', "
        "lights='mis', sampling='bsdf', integrator='wavefront', max_bounces=8, ..., aovs=(), "
        "progress=None) -> Render\n\n"
        "Renders `scene`. Every option of `swell render` is a keyword: its long name without "
        "'--', with '-' as '_' (--max-bounces: max_bounces); a flag takes True. Values are "
        "checked as the command line checks them, and refused with its message (ValueError); "
        "keywords not given keep the scene file's value, then the default. checkpoint=, "
        "checkpoint_interval= and resume= write and continue checkpoints as the command line "
        "does; output, stats_json and snapshot are the command line's: use Render.write and "
        "Render.stats.\n\n"
        "progress(done_spp, spp, seconds) is called on the calling thread while the render runs. "
        "The GIL is released meanwhile; Ctrl-C stops the render after the batch in flight and "
        "raises swell.RenderInterrupted (a KeyboardInterrupt) with the partial render as "
        ".render.");
  m.def("compare", &py_compare, py::arg("test"), py::arg("reference"), py::arg("block") = 16,
        "The statistics of `swell compare TEST REFERENCE --json`, as a dict (rel_mean_error, "
        "rmse, relmse, relmse_mean, block_rel_error_p95, ...). Each image is a path, a Render or "
        "an H x W x C float array.");
  m.def("denoise", &py_denoise, py::arg("image"), py::arg("albedo") = py::none(),
        py::arg("normal") = py::none(),
        "Denoises an H x W x 3 linear image (or a Render, or a path) with Intel Open Image "
        "Denoise's RT filter (HDR), the albedo and normal images, when given, as auxiliary "
        "images (prefiltered, then cleanAux). Needs pyoidn (scripts/setup.sh installs it); "
        "raises ValueError saying how to install it when it is missing.");
  m.def(
      "render_keywords",
      [] {
        py::list out;
        for (const auto& [k, kw] : render_keywords()) {
          if (!unavailable_options().count(k)) out.append(k);
        }
        out.append("aovs");  // --aov
        out.append("progress");
        return out;
      },
      "The keywords swell.render takes (the options of `swell render` it supports).");
}
