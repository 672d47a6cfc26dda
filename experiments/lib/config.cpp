// Experiment config parsing and sweep expansion; see config.h.
#include "experiments/lib/config.h"

#include <toml++/toml.h>

#include <filesystem>

#include "tracer/accel/tracer.h"
#include "tracer/core/error.h"

namespace octgi {
namespace {

struct Ctx {
  std::string file;
  long line(const toml::node& n) const { return static_cast<long>(n.source().begin.line); }
  [[noreturn]] void fail(const toml::node& n, const std::string& key, const std::string& what) const {
    throw InputError(file, line(n), key, what);
  }
  void only(const toml::table& t, std::initializer_list<std::string_view> keys, const std::string& where) const {
    for (auto&& [k, v] : t) {
      bool ok = false;
      for (auto a : keys) ok |= k.str() == a;
      if (!ok) fail(v, (where.empty() ? "" : where + ".") + std::string(k.str()), "unknown key");
    }
  }
  long long integer(const toml::node& n, const std::string& key, long long lo, long long hi) const {
    if (!n.is_integer()) fail(n, key, "expected an integer");
    long long v = *n.value<long long>();
    if (v < lo || v > hi) fail(n, key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) fail(n, key, "expected a string");
    return *n.value<std::string>();
  }
  bool boolean(const toml::node& n, const std::string& key) const {
    if (!n.is_boolean()) fail(n, key, "expected true or false");
    return *n.value<bool>();
  }
};

ParamValue to_param(const Ctx& ctx, const toml::node& n, const std::string& key) {
  ParamValue v;
  v.line = ctx.line(n);
  if (n.is_integer()) v.value = *n.value<long long>();
  else if (n.is_floating_point()) v.value = *n.value<double>();
  else if (n.is_string()) v.value = *n.value<std::string>();
  else if (n.is_boolean()) v.value = *n.value<bool>();
  else ctx.fail(n, key, "expected a number, string or boolean (or a list of them)");
  return v;
}

void apply_override(toml::table& root, const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set", 0, text, "expected key=value");
  std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::parse("v = \"" + value + "\"");  // bare words are strings
  }
  toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    auto dot = key.find('.', start);
    std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) {
      t->insert_or_assign(part, *parsed.get("v"));
      return;
    }
    if (!(*t)[part].is_table()) t->insert_or_assign(part, toml::table{});
    t = (*t)[part].as_table();
    start = dot + 1;
  }
}

}  // namespace

ExperimentConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  Ctx ctx{path};
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
    throw InputError(path, static_cast<long>(e.source().begin.line), "toml", std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o);
  ctx.only(root, {"experiment", "description", "scene", "seed", "threads", "tracer", "photons", "render", "reference", "store_error", "run", "output"}, "");
  ExperimentConfig c;
  c.path = path;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  auto need = [&](const toml::table& t, const char* key, const std::string& where) -> const toml::node& {
    const toml::node* n = t.get(key);
    if (!n) throw InputError(path, ctx.line(t), where.empty() ? key : where + "." + key, "missing");
    return *n;
  };
  c.name = ctx.string(need(root, "experiment", ""), "experiment");
  std::string scene = ctx.string(need(root, "scene", ""), "scene");
  c.scene_path = (!scene.empty() && scene[0] == '/') ? scene : (dir.empty() ? scene : dir + "/" + scene);
  if (!std::filesystem::exists(c.scene_path)) ctx.fail(*root.get("scene"), "scene", "scene file '" + c.scene_path + "' not found");
  c.seed = static_cast<std::uint64_t>(ctx.integer(need(root, "seed", ""), "seed", 0, (1ll << 62)));
  if (const toml::node* n = root.get("threads")) c.threads = static_cast<int>(ctx.integer(*n, "threads", 0, 1024));
  if (const toml::node* n = root.get("tracer")) {
    c.tracer = ctx.string(*n, "tracer");
    bool ok = false;
    for (const auto& t : tracer_names()) ok |= t == c.tracer;
    if (!ok) ctx.fail(*n, "tracer", "unknown tracer '" + c.tracer + "' (valid: kd_wald, kd_mt, embree)");
  }
  if (const toml::node* n = root.get("output")) c.output_dir = ctx.string(*n, "output");

  std::vector<std::size_t> emitted;
  const toml::table* photons = root["photons"].as_table();
  if (!photons) throw InputError(path, 0, "photons", "missing [photons] table");
  ctx.only(*photons, {"emitted"}, "photons");
  const toml::node& em = need(*photons, "emitted", "photons");
  if (const toml::array* a = em.as_array()) {
    for (const toml::node& x : *a) emitted.push_back(static_cast<std::size_t>(ctx.integer(x, "photons.emitted", 1, 2000000000)));
    if (emitted.empty()) ctx.fail(em, "photons.emitted", "empty list");
  } else {
    emitted.push_back(static_cast<std::size_t>(ctx.integer(em, "photons.emitted", 1, 2000000000)));
  }

  if (const toml::table* r = root["render"].as_table()) {
    ctx.only(*r, {"mode", "width", "height", "spp", "gather_rays", "direct_samples"}, "render");
    if (const toml::node* n = r->get("mode")) {
      std::string m = ctx.string(*n, "render.mode");
      if (m == "direct_visualization") c.render = RenderKind::direct_visualization;
      else if (m == "final_gather") c.render = RenderKind::final_gather;
      else if (m == "reference") c.render = RenderKind::reference;
      else if (m == "none") c.render = RenderKind::none;
      else ctx.fail(*n, "render.mode", "unknown mode '" + m + "' (valid: direct_visualization, final_gather, reference, none)");
    }
    if (const toml::node* n = r->get("width")) c.width = static_cast<int>(ctx.integer(*n, "render.width", 1, 16384));
    if (const toml::node* n = r->get("height")) c.height = static_cast<int>(ctx.integer(*n, "render.height", 1, 16384));
    if (const toml::node* n = r->get("spp")) c.spp = static_cast<int>(ctx.integer(*n, "render.spp", 1, 1 << 20));
    if (const toml::node* n = r->get("gather_rays")) c.gather_rays = static_cast<int>(ctx.integer(*n, "render.gather_rays", 0, 1 << 16));
    if (const toml::node* n = r->get("direct_samples")) c.direct_samples = static_cast<int>(ctx.integer(*n, "render.direct_samples", 0, 1 << 16));
  }
  if (const toml::table* r = root["reference"].as_table()) {
    ctx.only(*r, {"enabled", "spp", "downscale"}, "reference");
    if (const toml::node* n = r->get("enabled")) c.reference_enabled = ctx.boolean(*n, "reference.enabled");
    if (const toml::node* n = r->get("spp")) c.reference_spp = static_cast<int>(ctx.integer(*n, "reference.spp", 1, 1 << 20));
    if (const toml::node* n = r->get("downscale")) c.reference_downscale = static_cast<int>(ctx.integer(*n, "reference.downscale", 1, 64));
  }

  if (const toml::table* r = root["store_error"].as_table()) {
    ctx.only(*r, {"points", "samples"}, "store_error");
    if (const toml::node* n = r->get("points")) c.store_error_points = static_cast<int>(ctx.integer(*n, "store_error.points", 0, 1 << 20));
    if (const toml::node* n = r->get("samples")) c.store_error_samples = static_cast<int>(ctx.integer(*n, "store_error.samples", 1, 1 << 20));
  }
  const toml::array* runs = root["run"].as_array();
  if (!runs || runs->empty()) throw InputError(path, 0, "run", "no [[run]] entries");
  std::size_t index = 0;
  for (const toml::node& rn : *runs) {
    const toml::table* r = rn.as_table();
    if (!r) ctx.fail(rn, "run", "expected a table");
    ctx.only(*r, {"store", "params", "repeats", "pipeline"}, "run");
    std::string store = ctx.string(need(*r, "store", "run"), "run.store");
    const auto& names = store_names();
    if (std::find(names.begin(), names.end(), store) == names.end()) {
      std::string valid;
      for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
      ctx.fail(*r->get("store"), "run.store", "unknown store '" + store + "' (valid: " + valid + ")");
    }
    std::string pipeline = "list";
    if (const toml::node* n = r->get("pipeline")) {
      pipeline = ctx.string(*n, "run.pipeline");
      if (pipeline != "list" && pipeline != "stream") ctx.fail(*n, "run.pipeline", "expected 'list' or 'stream'");
      if (pipeline == "stream" && store != "octree_splat") ctx.fail(*n, "run.pipeline", "'stream' is for octree_splat only");
    }
    int repeats = 1;
    if (const toml::node* n = r->get("repeats")) repeats = static_cast<int>(ctx.integer(*n, "run.repeats", 1, 1000));
    // Parameter axes: scalars are one-element lists.
    std::vector<std::pair<std::string, std::vector<ParamValue>>> axes;
    if (const toml::node* pn = r->get("params")) {
      const toml::table* pt = pn->as_table();
      if (!pt) ctx.fail(*pn, "run.params", "expected a table");
      for (auto&& [k, v] : *pt) {
        std::vector<ParamValue> values;
        if (const toml::array* a = v.as_array()) {
          for (const toml::node& x : *a) values.push_back(to_param(ctx, x, "run.params." + std::string(k.str())));
          if (values.empty()) ctx.fail(v, "run.params." + std::string(k.str()), "empty list");
        } else {
          values.push_back(to_param(ctx, v, "run.params." + std::string(k.str())));
        }
        axes.push_back({std::string(k.str()), values});
      }
    }
    // Validate names and types once, on the first combination.
    {
      ParamMap first;
      for (auto& [k, vals] : axes) first[k] = vals[0];
      try {
        make_store(store, first);
      } catch (const ParamError& e) {
        throw InputError(path, e.line ? e.line : ctx.line(rn), "run.params." + e.key, e.what());
      }
    }
    std::vector<std::size_t> pos(axes.size(), 0);
    for (std::size_t e : emitted) {
      for (;;) {
        ExpandedRun x;
        x.store = store;
        x.pipeline = pipeline;
        x.emitted = e;
        x.line = ctx.line(rn);
        for (std::size_t a = 0; a < axes.size(); ++a) {
          x.params[axes[a].first] = axes[a].second[pos[a]];
          x.params_text += (x.params_text.empty() ? "" : ";") + axes[a].first + "=" + axes[a].second[pos[a]].text();
        }
        try {
          make_store(store, x.params);
        } catch (const ParamError& err) {
          throw InputError(path, err.line ? err.line : x.line, "run.params." + err.key, err.what());
        }
        for (int rep = 0; rep < repeats; ++rep) {
          x.repeat = rep;
          x.index = index++;
          c.runs.push_back(x);
        }
        std::size_t a = 0;
        while (a < axes.size() && ++pos[a] == axes[a].second.size()) pos[a++] = 0;
        if (a == axes.size()) break;
      }
    }
  }
  return c;
}

void make_quick(ExperimentConfig& c) {
  for (auto& r : c.runs) r.emitted = std::max<std::size_t>(1000, r.emitted / 20);
  c.width = std::max(16, (c.width ? c.width : 512) / 8);
  c.height = std::max(16, (c.height ? c.height : 512) / 8);
  c.gather_rays = std::max(4, c.gather_rays / 4);
  c.reference_spp = std::max(16, c.reference_spp / 8);
  c.store_error_points = std::min(c.store_error_points, 64);
  c.store_error_samples = std::max(16, c.store_error_samples / 8);
}

}  // namespace octgi
