// Experiment config parsing and sweep expansion; see config.h.
#include "experiments/lib/config.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "tracer/accel/tracer.h"
#include "tracer/core/checked_number.h"
#include "tracer/core/error.h"
#include "tracer/scene/toml_input.h"

namespace octgi {
namespace {

ParamValue to_param(const TomlInput& ctx, const toml::node& n, const std::string& key) {
  ParamValue v;
  v.line = ctx.line(n);
  if (n.is_integer()) v.value = *n.value<long long>();
  else if (n.is_floating_point()) v.value = *n.value<double>();
  else if (n.is_string()) v.value = *n.value<std::string>();
  else if (n.is_boolean()) v.value = *n.value<bool>();
  else ctx.fail(n, key, "expected a number, string or boolean (or a list of them)");
  return v;
}

// --set run.SEL.FIELD=value: SEL is a store name (every [[run]] of that store) or an index
// (the SEL-th [[run]], from 0); FIELD is store, repeats or pipeline, else a parameter in params.
void override_runs(toml::table& root, const std::string& key, const toml::node& value) {
  const auto dot = key.find('.', 4);
  const std::string sel = key.substr(4, dot == std::string::npos ? std::string::npos : dot - 4);
  const std::string field = dot == std::string::npos ? "" : key.substr(dot + 1);
  if (sel.empty() || field.empty() || field.find('.') != std::string::npos)
    throw InputError("--set", 0, key, "a run override is run.STORE.PARAM=value or run.INDEX.PARAM=value");
  toml::array* runs = root["run"].as_array();
  if (!runs || runs->empty()) throw InputError("--set", 0, key, "the config has no [[run]] to override");
  const bool by_index = sel.size() <= 6 && sel.find_first_not_of("0123456789") == std::string::npos;
  std::size_t matched = 0;
  std::string stores;
  for (std::size_t i = 0; i < runs->size(); ++i) {
    toml::table* run = runs->get(i)->as_table();
    if (!run) continue;
    const std::string store = run->get("store") ? run->get("store")->value_or(std::string()) : "";
    stores += (stores.empty() ? "" : ", ") + std::to_string(i) + ": " + store;
    if (by_index ? i != std::stoul(sel) : store != sel) continue;
    ++matched;
    if (field == "store" || field == "repeats" || field == "pipeline") {
      run->insert_or_assign(field, value);
    } else {
      if (!(*run)["params"].is_table()) run->insert_or_assign("params", toml::table{});
      (*run)["params"].as_table()->insert_or_assign(field, value);
    }
  }
  if (!matched) throw InputError("--set", 0, key, "no [[run]] with store or index '" + sel + "' (the config's: " + stores + ")");
}

void apply_override(toml::table& root, const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set", 0, text, "expected key=value");
  std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    try {
      parsed = toml::parse("v = \"" + value + "\"");  // bare words are strings
    } catch (const toml::parse_error& e) {
      throw InputError("--set", 0, key, "value '" + value + "' is neither a TOML value nor a bare word (" +
                                            std::string(e.description()) + ")");
    }
  }
  if (key.rfind("run.", 0) == 0) return override_runs(root, key, *parsed.get("v"));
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

toml::table parse_config_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
    throw InputError(path, static_cast<long>(e.source().begin.line), "toml", std::string(e.description()));
  }
}

void read_top(const TomlInput& in, const toml::table& root, ExperimentConfig& c) {
  const std::string dir = std::filesystem::path(c.path).parent_path().string();
  c.name = in.string(in.need(root, "experiment", ""), "experiment");
  const std::string scene = in.string(in.need(root, "scene", ""), "scene");
  c.scene_path = (!scene.empty() && scene[0] == '/') ? scene : (dir.empty() ? scene : dir + "/" + scene);
  if (!std::filesystem::exists(c.scene_path)) in.fail(*root.get("scene"), "scene", "scene file '" + c.scene_path + "' not found");
  const toml::node& seed = in.need(root, "seed", "");
  c.seeds.clear();
  if (const toml::array* a = seed.as_array()) {
    for (const toml::node& x : *a) c.seeds.push_back(static_cast<std::uint64_t>(in.integer(x, "seed", 0, (1ll << 62))));
    if (c.seeds.empty()) in.fail(seed, "seed", "empty list");
    for (std::size_t i = 0; i < c.seeds.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (c.seeds[i] == c.seeds[j]) in.fail(seed, "seed", "seed " + std::to_string(c.seeds[i]) + " appears twice");
  } else {
    c.seeds.push_back(static_cast<std::uint64_t>(in.integer(seed, "seed", 0, (1ll << 62))));
  }
  c.seed = c.seeds.front();
  if (const toml::node* n = root.get("threads")) c.threads = static_cast<int>(in.integer(*n, "threads", 0, 1024));
  if (const toml::node* n = root.get("rounds")) c.rounds = static_cast<int>(in.integer(*n, "rounds", 1, 1000));
  if (const toml::node* n = root.get("tracer")) {
    c.tracer = in.string(*n, "tracer");
    const auto& names = tracer_names();
    if (std::find(names.begin(), names.end(), c.tracer) == names.end())
      in.fail(*n, "tracer", "unknown tracer '" + c.tracer + "' (valid: kd_wald, kd_mt, embree)");
  }
  if (const toml::node* n = root.get("output")) c.output_dir = in.string(*n, "output");
}

std::vector<std::size_t> read_emitted(const TomlInput& in, const toml::table& root) {
  const toml::table* photons = root["photons"].as_table();
  if (!photons) throw InputError(in.file, 0, "photons", "missing [photons] table");
  in.only(*photons, {"emitted"}, "photons");
  const toml::node& em = in.need(*photons, "emitted", "photons");
  std::vector<std::size_t> emitted;
  if (const toml::array* a = em.as_array()) {
    for (const toml::node& x : *a) emitted.push_back(static_cast<std::size_t>(in.integer(x, "photons.emitted", 1, 2000000000)));
    if (emitted.empty()) in.fail(em, "photons.emitted", "empty list");
  } else {
    emitted.push_back(static_cast<std::size_t>(in.integer(em, "photons.emitted", 1, 2000000000)));
  }
  return emitted;
}

// An integer or a non-empty list of them, each in [lo, hi].
std::vector<int> integers(const TomlInput& in, const toml::node& n, const std::string& key, long long lo, long long hi) {
  std::vector<int> out;
  if (const toml::array* a = n.as_array()) {
    for (const toml::node& x : *a) out.push_back(static_cast<int>(in.integer(x, key, lo, hi)));
    if (out.empty()) in.fail(n, key, "empty list");
  } else {
    out.push_back(static_cast<int>(in.integer(n, key, lo, hi)));
  }
  return out;
}

void read_render(const TomlInput& in, const toml::table& root, ExperimentConfig& c) {
  if (const toml::table* r = root["render"].as_table()) {
    in.only(*r, {"mode", "width", "height", "spp", "gather_rays", "direct_samples", "error_map"}, "render");
    if (const toml::node* n = r->get("mode")) {
      const std::string m = in.string(*n, "render.mode");
      if (m == "direct_visualization") c.render = RenderKind::direct_visualization;
      else if (m == "final_gather") c.render = RenderKind::final_gather;
      else if (m == "reference") c.render = RenderKind::reference;
      else if (m == "none") c.render = RenderKind::none;
      else in.fail(*n, "render.mode", "unknown mode '" + m + "' (valid: direct_visualization, final_gather, reference, none)");
    }
    if (const toml::node* n = r->get("width")) c.width = static_cast<int>(in.integer(*n, "render.width", 1, 16384));
    if (const toml::node* n = r->get("height")) c.height = static_cast<int>(in.integer(*n, "render.height", 1, 16384));
    if (const toml::node* n = r->get("spp")) c.spp_list = integers(in, *n, "render.spp", 1, 1 << 20);
    if (const toml::node* n = r->get("gather_rays")) c.gather_rays_list = integers(in, *n, "render.gather_rays", 0, 1 << 16);
    c.spp = c.spp_list.front();
    c.gather_rays = c.gather_rays_list.front();
    if (const toml::node* n = r->get("direct_samples")) c.direct_samples = static_cast<int>(in.integer(*n, "render.direct_samples", 0, 1 << 16));
    if (const toml::node* n = r->get("error_map")) c.error_map = in.boolean(*n, "render.error_map");
  }
  if (const toml::table* r = root["reference"].as_table()) {
    in.only(*r, {"enabled", "spp", "downscale"}, "reference");
    if (const toml::node* n = r->get("enabled")) c.reference_enabled = in.boolean(*n, "reference.enabled");
    if (const toml::node* n = r->get("spp")) c.reference_spp = static_cast<int>(in.integer(*n, "reference.spp", 1, 1 << 20));
    if (const toml::node* n = r->get("downscale")) c.reference_downscale = static_cast<int>(in.integer(*n, "reference.downscale", 1, 64));
  }
  if (const toml::table* r = root["error"].as_table()) {
    in.only(*r, {"decompose", "converged_spp", "converged_gather_rays"}, "error");
    if (const toml::node* n = r->get("decompose")) c.decompose = in.boolean(*n, "error.decompose");
    if (const toml::node* n = r->get("converged_spp")) c.converged_spp = static_cast<int>(in.integer(*n, "error.converged_spp", 1, 1 << 16));
    if (const toml::node* n = r->get("converged_gather_rays"))
      c.converged_gather_rays = static_cast<int>(in.integer(*n, "error.converged_gather_rays", 1, 1 << 16));
  }
  if (const toml::table* r = root["store_error"].as_table()) {
    in.only(*r, {"points", "samples", "at"}, "store_error");
    if (const toml::node* n = r->get("at")) {
      c.store_error_at = in.string(*n, "store_error.at");
      if (c.store_error_at != "surface" && c.store_error_at != "gather_hits")
        in.fail(*n, "store_error.at", "unknown '" + c.store_error_at + "' (valid: surface, gather_hits)");
    }
    if (const toml::node* n = r->get("points")) c.store_error_points = static_cast<int>(in.integer(*n, "store_error.points", 0, 1 << 20));
    if (const toml::node* n = r->get("samples")) c.store_error_samples = static_cast<int>(in.integer(*n, "store_error.samples", 1, 1 << 20));
  }
}

// make_store checks names, types and declared ranges; its ParamError becomes a config error.
void check_params(const TomlInput& in, const std::string& store, const ParamMap& params, long run_line) {
  try {
    make_store(store, params);
  } catch (const ParamError& e) {
    throw InputError(in.file, e.line ? e.line : run_line, "run.params." + e.key, e.what());
  }
}

// One [[run]] for one seed: its parameter lists expand into their cartesian product, for each
// emitted count, pixel sample count and gather ray count, each combination `repeats` times;
// every combination is validated here, at load.
void expand_run(const TomlInput& in, const toml::node& rn, const std::vector<std::size_t>& emitted, std::uint64_t seed,
                ExperimentConfig& c) {
  const toml::table* r = rn.as_table();
  if (!r) in.fail(rn, "run", "expected a table");
  in.only(*r, {"store", "params", "repeats", "pipeline"}, "run");
  const std::string store = in.string(in.need(*r, "store", "run"), "run.store");
  const auto& names = store_names();
  if (std::find(names.begin(), names.end(), store) == names.end())
    in.fail(*r->get("store"), "run.store", "unknown store '" + store + "' (valid: " + store_names_text() + ")");
  std::string pipeline = "list";
  if (const toml::node* n = r->get("pipeline")) {
    pipeline = in.string(*n, "run.pipeline");
    if (pipeline != "list" && pipeline != "stream") in.fail(*n, "run.pipeline", "expected 'list' or 'stream'");
    if (pipeline == "stream" && !store_streams(store))
      in.fail(*n, "run.pipeline", "'stream' needs a store that takes photons while they are traced; '" + store + "' does not");
  }
  int repeats = 1;
  if (const toml::node* n = r->get("repeats")) repeats = static_cast<int>(in.integer(*n, "run.repeats", 1, 1000));
  // Parameter axes: scalars are one-element lists.
  std::vector<std::pair<std::string, std::vector<ParamValue>>> axes;
  if (const toml::node* pn = r->get("params")) {
    const toml::table* pt = pn->as_table();
    if (!pt) in.fail(*pn, "run.params", "expected a table");
    for (auto&& [k, v] : *pt) {
      const std::string key = "run.params." + std::string(k.str());
      std::vector<ParamValue> values;
      if (const toml::array* a = v.as_array()) {
        for (const toml::node& x : *a) values.push_back(to_param(in, x, key));
        if (values.empty()) in.fail(v, key, "empty list");
      } else {
        values.push_back(to_param(in, v, key));
      }
      axes.push_back({std::string(k.str()), values});
    }
  }
  // The expansion's size before any of it is made (a short config can name 1e8 runs); counted in
  // double, so no product of list lengths can wrap.
  double count = static_cast<double>(emitted.size()) * c.spp_list.size() * c.gather_rays_list.size() * repeats;
  for (const auto& axis : axes) count *= static_cast<double>(axis.second.size());
  if (static_cast<double>(c.runs.size()) + count > static_cast<double>(kMaxRuns))
    in.fail(rn, "run", "expands to " + number_text(static_cast<double>(c.runs.size()) + count) +
                           " runs with the seeds before it; at most " + std::to_string(kMaxRuns) +
                           " per config (split the sweep, or run it in shards)");
  std::vector<std::size_t> pos(axes.size(), 0);
  for (std::size_t e : emitted)
    for (int spp : c.spp_list)
      for (int rays : c.gather_rays_list) {
        for (;;) {
          ExpandedRun x;
          x.store = store;
          x.pipeline = pipeline;
          x.emitted = e;
          x.seed = seed;
          x.spp = spp;
          x.gather_rays = rays;
          x.line = in.line(rn);
          for (std::size_t a = 0; a < axes.size(); ++a) {
            x.params[axes[a].first] = axes[a].second[pos[a]];
            x.params_text += (x.params_text.empty() ? "" : ";") + axes[a].first + "=" + axes[a].second[pos[a]].text();
          }
          check_params(in, store, x.params, x.line);
          for (int rep = 0; rep < repeats; ++rep) {
            x.repeat = rep;
            x.index = c.runs.size();
            c.runs.push_back(x);
          }
          std::size_t a = 0;
          while (a < axes.size() && ++pos[a] == axes[a].second.size()) pos[a++] = 0;
          if (a == axes.size()) break;
        }
      }
}

}  // namespace

ExperimentConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  const TomlInput in{path};
  toml::table root = parse_config_file(path);
  for (const auto& o : overrides) apply_override(root, o);
  in.only(root, {"experiment", "description", "scene", "seed", "threads", "rounds", "tracer", "photons", "render", "reference",
                 "store_error", "error", "run", "output"}, "");
  ExperimentConfig c;
  c.path = path;
  read_top(in, root, c);
  const std::vector<std::size_t> emitted = read_emitted(in, root);
  read_render(in, root, c);
  const toml::array* runs = root["run"].as_array();
  if (!runs || runs->empty()) throw InputError(path, 0, "run", "no [[run]] entries");
  // Seeds outermost: every run of one seed, then the next (photon lists are reused within one);
  // within a seed, round by round.
  for (std::uint64_t seed : c.seeds) {
    const std::size_t first = c.runs.size();
    for (const toml::node& rn : *runs) expand_run(in, rn, emitted, seed, c);
    const std::size_t per_round = c.runs.size() - first;
    if (static_cast<double>(c.runs.size()) + static_cast<double>(per_round) * (c.rounds - 1) > static_cast<double>(kMaxRuns))
      throw InputError(path, in.line(*root.get("rounds")), "rounds", "the runs times " + std::to_string(c.rounds) + " rounds exceed " +
                                              std::to_string(kMaxRuns) + " runs per config");
    for (int round = 1; round < c.rounds; ++round)
      for (std::size_t i = first; i < first + per_round; ++i) {
        ExpandedRun x = c.runs[i];
        x.round = round;
        x.index = c.runs.size();
        c.runs.push_back(std::move(x));
      }
  }
  // The copy kept beside the results: overrides applied, the scene as an absolute path (the copy
  // lives elsewhere than the config it came from).
  root.insert_or_assign("scene", std::filesystem::absolute(c.scene_path).lexically_normal().string());
  std::ostringstream effective;
  effective << "# " << path << (overrides.empty() ? "" : " with --set");
  for (const auto& o : overrides) effective << " " << o;
  effective << "\n" << root << "\n";
  c.effective_toml = effective.str();
  return c;
}

void make_quick(ExperimentConfig& c) {
  for (auto& r : c.runs) r.emitted = std::max<std::size_t>(1000, r.emitted / 20);
  c.width = std::max(16, (c.width ? c.width : 512) / 8);
  c.height = std::max(16, (c.height ? c.height : 512) / 8);
  c.gather_rays = std::max(4, c.gather_rays / 4);
  for (auto& r : c.runs) r.gather_rays = std::max(4, r.gather_rays / 4);
  c.reference_spp = std::max(16, c.reference_spp / 8);
  c.store_error_points = std::min(c.store_error_points, 64);
  c.store_error_samples = std::max(16, c.store_error_samples / 8);
  c.converged_spp = std::max(2, c.converged_spp / 4);
  c.converged_gather_rays = std::max(16, c.converged_gather_rays / 4);
}

}  // namespace octgi
