#include "stages/impact/dem_scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include "engine/core/json_path.hpp"
#include "engine/core/param_spec.hpp"
#include "engine/core/registry.hpp"
#include "engine/core/units.hpp"
#include "stages/dem/flow/simple_flows.hpp"
#include "stages/dem/geometry/plane_wall.hpp"
#include "stages/dem/timestep.hpp"
#include "stages/impact/impact_params.hpp"

namespace dpiflow::impact {
namespace {

using dem::Vec3;

using namespace dpiflow::param;

// SI value of a JSON number or "quantity unit" string; records a problem and returns nullopt otherwise.
std::optional<double> q(const Json& v, const std::string& unit, const std::string& path,
                        std::vector<Diagnostic>& pr) {
  try {
    return quantity(v, unit);
  } catch (const std::exception& e) {
    pr.push_back({"", 0, 0, path, e.what()});
    return std::nullopt;
  }
}

Json vec3(const Json& v, const std::string& unit, const std::string& path, std::vector<Diagnostic>& pr) {
  if (!v.is_array() || v.size() != 3) {
    pr.push_back({"", 0, 0, path, "expected a list of three numbers [x, y, z]"});
    return nullptr;
  }
  Json out = Json::array();
  for (std::size_t i = 0; i < 3; ++i) {
    auto x = q(v[i], unit, path + "[" + std::to_string(i) + "]", pr);
    out.push_back(x ? canonical_double(*x) : 0.0);
  }
  return out;
}

const std::map<std::string, std::string>& material_keys() {
  static const std::map<std::string, std::string> k = {
      {"density", "kg/m^3"}, {"youngs_modulus", "Pa"}, {"poisson", ""}, {"hamaker", "J"},
      {"friction", ""},      {"rolling_friction", ""}, {"damping", ""}, {"surface_energy", "J/m^2"}};
  return k;
}

// Normalises one mapping with known keys: unit conversion, unknown keys reported with a hint.
Json normalize_map(const Json& m, const std::string& path, const std::map<std::string, std::string>& scalars,
                   const std::map<std::string, std::string>& vectors, const std::vector<std::string>& texts,
                   std::vector<Diagnostic>& pr) {
  Json out = Json::object();
  if (!m.is_object()) {
    pr.push_back({"", 0, 0, path, "expected a mapping"});
    return out;
  }
  std::vector<std::string> known;
  for (const auto& [k, u] : scalars) known.push_back(k);
  for (const auto& [k, u] : vectors) known.push_back(k);
  for (const auto& k : texts) known.push_back(k);
  for (const auto& [k, v] : m.items()) {
    const std::string p = path + "." + k;
    if (auto it = scalars.find(k); it != scalars.end()) {
      if (v.is_boolean())
        out[k] = v;
      else if (auto x = q(v, it->second, p, pr))
        out[k] = canonical_double(*x);
    } else if (auto iv = vectors.find(k); iv != vectors.end()) {
      if (iv->first == "box") {
        if (!v.is_array() || v.size() != 2)
          pr.push_back({"", 0, 0, p, "expected [[x0, y0, z0], [x1, y1, z1]]"});
        else
          out[k] = Json::array({vec3(v[0], "m", p + "[0]", pr), vec3(v[1], "m", p + "[1]", pr)});
      } else
        out[k] = vec3(v, iv->second, p, pr);
    } else if (std::find(texts.begin(), texts.end(), k) != texts.end()) {
      if (!v.is_string())
        pr.push_back({"", 0, 0, p, "expected a name"});
      else
        out[k] = v;
    } else {
      std::string msg = "unknown key '" + k + "'";
      const auto h = nearest(k, known);
      if (!h.empty()) msg += " (did you mean '" + h + "'?)";
      pr.push_back({"", 0, 0, p, msg});
    }
  }
  return out;
}

Json list_of(const Json& v, const std::string& path, std::vector<Diagnostic>& pr,
             const std::function<Json(const Json&, const std::string&)>& each) {
  Json out = Json::array();
  if (v.is_null()) return out;
  if (!v.is_array()) {
    pr.push_back({"", 0, 0, path, "expected a list"});
    return out;
  }
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(each(v[i], path + "[" + std::to_string(i) + "]"));
  return out;
}

// Input checks of scene entries (after unit conversion), so that a bad scene is an input error with a key
// path, not a failed run.
void require_positive(const Json& o, const char* key, const std::string& path, std::vector<Diagnostic>& pr) {
  if (!o.contains(key) || !o[key].is_number()) return;
  const double v = o[key].get<double>();
  if (!(v > 0) || !std::isfinite(v))
    pr.push_back({"", 0, 0, path + "." + key, std::string(key) + " must be positive, got " + o[key].dump()});
}

double norm3(const Json& v) {
  if (!v.is_array() || v.size() != 3) return -1;
  double s = 0;
  for (const auto& x : v) s += x.is_number() ? x.get<double>() * x.get<double>() : 0;
  return std::sqrt(s);
}

void require_speed(const Json& o, const char* key, const std::string& path, std::vector<Diagnostic>& pr) {
  const double s = o.contains(key) ? norm3(o[key]) : -1;
  if (s <= kMaxSceneSpeed) return;
  std::ostringstream os;
  os << "speed " << s << " m/s is out of range: a dem scene takes speeds up to " << kMaxSceneSpeed
     << " m/s (the contact models assume speeds far below the speed of sound in the solids)";
  pr.push_back({"", 0, 0, path + "." + key, os.str()});
}

void require_direction(const Json& o, const char* key, const std::string& path, std::vector<Diagnostic>& pr) {
  const double n = o.contains(key) ? norm3(o[key]) : -1;
  if (n < 0 || (n > 0 && std::isfinite(n))) return;
  pr.push_back({"", 0, 0, path + "." + key,
                std::string(key) + " must be a non-zero direction [x, y, z], got " + o[key].dump()});
}

void require_count(const Json& o, const std::string& path, std::vector<Diagnostic>& pr) {
  if (!o.contains("count") || !o["count"].is_number()) return;
  const double c = o["count"].get<double>();
  if (!(c >= 1) || c != std::floor(c) || c > 1e7)
    pr.push_back({"", 0, 0, path + ".count",
                  "count must be a whole number of particles from 1 to 1e7, got " + o["count"].dump()});
}

// Material values that make no physical sense (a negative density gave a run with negative masses).
void check_material(const Json& m, const std::string& path, std::vector<Diagnostic>& pr) {
  for (const auto& [k, v] : m.items()) {
    if (!v.is_number()) continue;
    const double x = v.get<double>();
    const bool positive = k == "density" || k == "youngs_modulus";
    const bool ok = k == "poisson" ? x > -1 && x < 0.5 : positive ? x > 0 : x >= 0;
    if (!ok)
      pr.push_back({"", 0, 0, path + "." + k,
                    k +
                        (k == "poisson" ? " must be in (-1, 0.5)"
                         : positive     ? " must be positive"
                                        : " must not be negative") +
                        ", got " + v.dump()});
  }
}

Vec3 v3(const Json& j, const Vec3& def = Vec3::Zero()) {
  if (!j.is_array() || j.size() != 3) return def;
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

// Listed particles that start overlapping each other or a wall by more than overlap_limit (of the smaller
// radius) fail the guard at t = 0: say so at input, naming both. Pairs are checked up to kMaxPairCheck
// particles (beyond that the run's guard still catches them).
void check_start_overlaps(const Json& out, std::vector<Diagnostic>& pr) {
  constexpr std::size_t kMaxPairCheck = 5000;
  const double limit = out.value("overlap_limit", 0.5);
  const Json& ps = out["particles"];
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const auto& o : ps) {
    const bool ok = o.contains("position") && o["position"].is_array() && o.contains("diameter");
    x.push_back(ok ? v3(o["position"]) : Vec3::Constant(NAN));
    r.push_back(ok ? 0.5 * o["diameter"].get<double>() : NAN);
  }
  auto report = [&](std::size_t i, const std::string& what, double ratio) {
    std::ostringstream os;
    os << "particle " << i << " starts overlapping " << what << " by " << ratio
       << " of the smaller radius (overlap_limit " << limit << "): move it apart";
    pr.push_back({"", 0, 0, "particles[" + std::to_string(i) + "].position", os.str()});
  };
  const std::size_t n = x.size() <= kMaxPairCheck ? x.size() : 0;
  for (std::size_t i = 0; i < n && pr.size() < 20; ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const double ratio = (r[i] + r[j] - (x[i] - x[j]).norm()) / std::min(r[i], r[j]);
      if (ratio > limit) report(i, "particles[" + std::to_string(j) + "]", ratio);
    }
  const Json& ws = out["walls"];
  for (std::size_t w = 0; w < ws.size(); ++w) {
    const Vec3 nrm = v3(ws[w].value("normal", Json()), Vec3::UnitZ());
    if (!(nrm.norm() > 0)) continue;
    const Vec3 p = v3(ws[w].value("point", Json()));
    for (std::size_t i = 0; i < x.size() && pr.size() < 20; ++i) {
      const double ratio = (r[i] - (x[i] - p).dot(nrm.normalized())) / r[i];
      if (ratio > limit) report(i, "walls[" + std::to_string(w) + "]", ratio);
    }
  }
}

void write_vtk(const std::string& path, const dem::Particles& p, bool vtp) {
  std::ofstream f(path);
  f << std::setprecision(9);
  const std::size_t n = p.size();
  if (!vtp) {
    f << "# vtk DataFile Version 3.0\ndpiflow dem snapshot\nASCII\nDATASET POLYDATA\nPOINTS " << n
      << " double\n";
    for (std::size_t i = 0; i < n; ++i) f << p.x[i].x() << " " << p.x[i].y() << " " << p.x[i].z() << "\n";
    f << "VERTICES " << n << " " << 2 * n << "\n";
    for (std::size_t i = 0; i < n; ++i) f << "1 " << i << "\n";
    f << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) f << p.radius[i] << "\n";
    f << "VECTORS velocity double\n";
    for (std::size_t i = 0; i < n; ++i) f << p.v[i].x() << " " << p.v[i].y() << " " << p.v[i].z() << "\n";
    return;
  }
  f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
       "byte_order=\"LittleEndian\">\n<PolyData>\n"
    << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n<Points>\n"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) f << p.x[i].x() << " " << p.x[i].y() << " " << p.x[i].z() << "\n";
  f << "</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
       "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) f << i << "\n";
  f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) f << i + 1 << "\n";
  f << "</DataArray>\n</Verts>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) f << p.radius[i] << "\n";
  f << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
       "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) f << p.v[i].x() << " " << p.v[i].y() << " " << p.v[i].z() << "\n";
  f << "</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
}

}  // namespace

std::vector<ParamSpec> dem_scene_param_specs() {
  std::vector<ParamSpec> v;
  v.push_back(object("materials", Json::object(), "named materials"));
  v.push_back(object("particles", Json::array(), "particles listed one by one"));
  v.push_back(object("generate", Json::array(), "particles generated at random in boxes"));
  v.push_back(object("walls", Json::array(), "plane walls"));
  v.push_back(object("flow", Json::object(), "prescribed flow for drag"));
  v.push_back(text_list("effects", Json::array({"hertz", "damping"}),
                        {"hertz", "jkr", "damping", "mindlin", "rolling", "vdw", "drag", "gravity"},
                        "effects of the scene"));
  v.push_back(number_list("gravity", "m/s^2", "", Json::array({0.0, 0.0, -9.81}), "gravity vector"));
  v.push_back(num("duration", "s", "us", nullptr, 0.0, 10.0, "simulated time"));
  v.push_back(num("dt", "s", "ns", 0.0, 0.0, std::nullopt, "fixed time step; 0 = derived"));
  v.push_back(num("dt_factor", "", "", 0.1, 1e-3, 1.0, "derived step = dt_factor x Rayleigh time"));
  v.push_back(text("dt_rule", "launch", {"launch", "adaptive"},
                   "derived step (dt = 0): launch = once, at expected_speed; adaptive = after every step, at "
                   "the largest speed of approach among the pairs in range (docs/impact.md, \"Time step\")"));
  v.push_back(num("steps_per_contact", "", "", 30.0, 1.0, 1e6,
                  "the derived step gives at least this many steps per Hertz contact time"));
  v.push_back(num("h_min", "m", "nm", 0.4e-9, std::nullopt, std::nullopt, "vdW minimum separation"));
  v.push_back(num("h_cut", "m", "nm", 100e-9, std::nullopt, std::nullopt, "vdW cut-off"));
  v.push_back(
      num("expected_speed", "m/s", "", 0.0, 0.0, kMaxSceneSpeed,
          "largest relative speed for the Hertz time-step check; 0 = twice the largest initial speed"));
  v.push_back(num("overlap_limit", "", "", 0.5, std::nullopt, std::nullopt,
                  "guard: largest overlap / smaller radius"));
  v.push_back(boolean("outputs.final_state", true, "table dem_particle: final state of every particle"));
  v.push_back(boolean("outputs.contacts", true, "table dem_contact: history of every contact"));
  v.push_back(num("outputs.vtk_interval", "s", "us", 0.0, std::nullopt, std::nullopt,
                  "VTK snapshot interval; 0 = none"));
  v.push_back(text("outputs.vtk_format", "legacy", {"legacy", "vtp"}, "legacy (.vtk) or vtp"));
  return v;
}

Json normalize_dem_scene(const Json& params, std::vector<Diagnostic>& pr) {
  Json out = params;
  Json mats = Json::object();
  if (params.contains("materials") && params["materials"].is_object())
    for (const auto& [name, m] : params["materials"].items()) {
      mats[name] = normalize_map(m, "materials." + name, material_keys(), {}, {}, pr);
      check_material(mats[name], "materials." + name, pr);
    }
  out["materials"] = mats;
  auto check_mat = [&](const Json& o, const std::string& path) {
    if (!o.contains("material")) {
      pr.push_back({"", 0, 0, path, "missing key 'material'"});
      return;
    }
    const std::string name = o["material"].get<std::string>();
    if (!mats.contains(name)) {
      std::vector<std::string> names;
      for (const auto& [k, x] : mats.items()) names.push_back(k);
      std::string msg = "unknown material '" + name + "'";
      const auto h = nearest(name, names);
      if (!h.empty()) msg += " (did you mean '" + h + "'?)";
      pr.push_back({"", 0, 0, path + ".material", msg});
    }
  };
  out["particles"] =
      list_of(params.value("particles", Json()), "particles", pr, [&](const Json& e, const std::string& p) {
        Json o = normalize_map(e, p, {{"diameter", "m"}, {"fixed", ""}},
                               {{"position", "m"}, {"velocity", "m/s"}, {"spin", "rad/s"}}, {"material"}, pr);
        if (!o.contains("position")) pr.push_back({"", 0, 0, p, "missing key 'position'"});
        if (!o.contains("diameter")) pr.push_back({"", 0, 0, p, "missing key 'diameter'"});
        require_positive(o, "diameter", p, pr);
        require_speed(o, "velocity", p, pr);
        check_mat(o, p);
        return o;
      });
  out["generate"] =
      list_of(params.value("generate", Json()), "generate", pr, [&](const Json& e, const std::string& p) {
        Json o = normalize_map(e, p, {{"count", ""}, {"diameter", "m"}, {"seed", ""}},
                               {{"box", "m"}, {"velocity", "m/s"}}, {"material"}, pr);
        for (const char* k : {"count", "diameter", "box"})
          if (!o.contains(k)) pr.push_back({"", 0, 0, p, std::string("missing key '") + k + "'"});
        require_positive(o, "diameter", p, pr);
        require_count(o, p, pr);
        require_speed(o, "velocity", p, pr);
        check_mat(o, p);
        return o;
      });
  out["walls"] =
      list_of(params.value("walls", Json()), "walls", pr, [&](const Json& e, const std::string& p) {
        Json o = normalize_map(e, p, {}, {{"point", "m"}, {"normal", ""}}, {"type", "material", "name"}, pr);
        if (o.value("type", "plane") != "plane")
          pr.push_back({"", 0, 0, p + ".type", "only 'plane' walls exist in a dem scene"});
        require_direction(o, "normal", p, pr);
        check_mat(o, p);
        return o;
      });
  if (params.contains("flow") && !params["flow"].empty())
    out["flow"] = normalize_map(params["flow"], "flow", {{"thickness", "m"}},
                                {{"velocity", "m/s"}, {"origin", "m"}, {"normal", ""}}, {"type"}, pr);
  if (out.contains("flow")) {
    require_speed(out["flow"], "velocity", "flow", pr);
    require_direction(out["flow"], "normal", "flow", pr);
  }
  if (pr.empty()) check_start_overlaps(out, pr);
  if (out["particles"].empty() && out["generate"].empty())
    pr.push_back(
        {"", 0, 0, "particles", "the scene has no particles: list them under `particles` or `generate`"});
  return out;
}

void build_dem_scene(const Json& p, dem::System& s, double* dt, std::vector<std::string>* warnings) {
  std::map<std::string, int> ids;
  for (const auto& [name, m] : p.at("materials").items()) {
    dem::Material mat;
    mat.name = name;
    mat.density = m.value("density", 1000.0);
    mat.youngs = m.value("youngs_modulus", 1e8);
    mat.poisson = m.value("poisson", 0.3);
    mat.hamaker = m.value("hamaker", 0.0);
    mat.friction = m.value("friction", 0.3);
    mat.rolling = m.value("rolling_friction", 0.01);
    mat.damping_n = mat.damping_t = m.value("damping", 0.3);
    mat.surface_energy = m.value("surface_energy", 0.0);
    ids[name] = s.materials.add(mat);
  }
  auto mat_of = [&](const Json& o, const std::string& where) {
    auto it = ids.find(o.value("material", ""));
    if (it == ids.end()) throw StageError(where + ": unknown material");
    return it->second;
  };
  const Json& parts = p.at("particles");
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Json& o = parts[i];
    const int m = mat_of(o, "particles[" + std::to_string(i) + "]");
    s.particles.add(v3(o["position"]), o["diameter"].get<double>(), s.materials[m].density, m,
                    v3(o.value("velocity", Json())), v3(o.value("spin", Json())),
                    o.value("fixed", 0.0) != 0.0);
  }
  const Json& gens = p.at("generate");
  for (std::size_t g = 0; g < gens.size(); ++g) {
    const Json& o = gens[g];
    const int m = mat_of(o, "generate[" + std::to_string(g) + "]");
    const double d = o["diameter"].get<double>();
    const Vec3 lo = v3(o["box"][0]), hi = v3(o["box"][1]);
    std::mt19937_64 rng(static_cast<std::uint64_t>(o.value("seed", 1.0)));
    std::uniform_real_distribution<double> u(0, 1);
    const int count = static_cast<int>(o["count"].get<double>());
    const std::size_t first = s.particles.size();
    long tries = 0;
    for (int k = 0; k < count;) {
      if (++tries > 1000L * count + 1000)
        throw StageError("generate[" + std::to_string(g) + "]: cannot place " + std::to_string(count) +
                         " particles without overlap in the box");
      const Vec3 x = lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
      bool ok = true;
      for (std::size_t j = first; j < s.particles.size() && ok; ++j)
        if ((s.particles.x[j] - x).norm() < s.particles.radius[j] + 0.5 * d) ok = false;
      if (!ok) continue;
      s.particles.add(x, d, s.materials[m].density, m, v3(o.value("velocity", Json())));
      ++k;
    }
  }
  const Json& walls = p.at("walls");
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Json& o = walls[w];
    const int m = mat_of(o, "walls[" + std::to_string(w) + "]");
    s.add_wall(std::make_shared<dem::PlaneWall>(v3(o.value("point", Json())),
                                                v3(o.value("normal", Json()), Vec3::UnitZ())),
               m, o.value("name", "wall" + std::to_string(w)));
  }
  if (p.contains("flow") && p["flow"].is_object() && !p["flow"].empty()) {
    const Json& f = p["flow"];
    const Vec3 u = v3(f.value("velocity", Json()));
    if (f.value("type", "uniform") == "linear_shear")
      s.options.body.flow = std::make_shared<dem::LinearShearFlow>(
          u, v3(f.value("origin", Json())), v3(f.value("normal", Json()), Vec3::UnitZ()),
          f.value("thickness", 100e-6));
    else
      s.options.body.flow = std::make_shared<dem::UniformFlow>(u);
  }
  const Json g = p.value("gravity", Json::array({0.0, 0.0, -9.81}));
  s.options.body.gravity = v3(g, Vec3(0, 0, -9.81));
  s.options.h_min = p.value("h_min", 0.4e-9);
  s.options.h_cut = p.value("h_cut", 100e-9);
  s.options.overlap_limit = p.value("overlap_limit", 0.5);
  try {
    s.set_effects(p.value("effects", std::vector<std::string>{"hertz", "damping"}));
  } catch (const std::invalid_argument& e) {
    throw StageError(std::string("effects: ") + e.what());
  }
  if (s.particles.size() == 0)
    throw StageError("the scene has no particles (keys `particles` or `generate`)");
  double vmax = p.value("expected_speed", 0.0);
  if (vmax <= 0)
    for (std::size_t i = 0; i < s.particles.size(); ++i) vmax = std::max(vmax, 2 * s.particles.v[i].norm());
  const double factor = p.value("dt_factor", 0.1), fixed = p.value("dt", 0.0);
  const double spc = p.value("steps_per_contact", 30.0);
  const auto ts = dem::choose_time_step(s, std::max(vmax, 0.1), factor, fixed, spc);
  if (warnings) *warnings = ts.warnings;
  *dt = ts.dt;
  if (p.value("dt_rule", std::string("launch")) == "adaptive" && fixed <= 0)
    s.options.adaptive = dem::adaptive_step(ts, factor, spc);
}

StageOutput run_dem_scene(const StageInput& in, StageContext& ctx) {
  const Json& p = in.params;
  dem::System s;
  double dt = 0;
  StageOutput out;
  build_dem_scene(p, s, &dt, &out.warnings);
  const bool contacts = json_at(p, "outputs.contacts") ? json_at(p, "outputs.contacts")->get<bool>() : true;
  const bool final_state =
      json_at(p, "outputs.final_state") ? json_at(p, "outputs.final_state")->get<bool>() : true;
  const double vtk_dt = number_at(p, "outputs.vtk_interval", 0);
  const Json* fmt = json_at(p, "outputs.vtk_format");
  const bool vtp = fmt && *fmt == "vtp";
  s.enable_contact_log(contacts);
  s.init(dt);
  const long steps = std::lround(p.at("duration").get<double>() / dt);
  const long vtk_every = vtk_dt > 0 ? std::max(1L, std::lround(vtk_dt / dt)) : 0;
  const std::string dir = in.artefact_dir.empty() ? in.work_dir : in.artefact_dir;
  int snap = 0;
  auto snapshot = [&]() {
    if (dir.empty()) return;
    std::ostringstream name;
    name << dir << "/snapshot_" << std::setw(6) << std::setfill('0') << snap++ << (vtp ? ".vtp" : ".vtk");
    write_vtk(name.str(), s.particles, vtp);
  };
  if (vtk_every) snapshot();
  const long chunk = std::max(1L, steps / 100);
  if (s.adaptive()) {  // the step changes: snapshots and progress by time
    const double duration = p.at("duration").get<double>();
    const double every = vtk_dt > 0 ? vtk_dt : duration / 100;
    for (long k = 1; s.time() < duration - 0.5 * s.dt(); ++k) {
      const double target = std::min(static_cast<double>(k) * every, duration);
      s.run_until(target);
      if (vtk_dt > 0 && target == static_cast<double>(k) * every) snapshot();
      if (ctx.cancelled()) throw StageError("dem: cancelled");
      ctx.progress(std::min(1.0, s.time() / duration), "dem");
    }
  } else {  // a fixed step: counted in steps, exactly
    for (long done = 0; done < steps;) {
      const long n =
          vtk_every ? std::min(vtk_every - done % vtk_every, steps - done) : std::min(chunk, steps - done);
      s.run(n);
      done += n;
      if (vtk_every && done % vtk_every == 0) snapshot();
      if (ctx.cancelled()) throw StageError("dem: cancelled");
      ctx.progress(static_cast<double>(done) / static_cast<double>(std::max(1L, steps)), "dem");
    }
  }
  s.guard();
  s.close_contact_log();
  out.result = {{"steps", s.stats().steps},
                {"dt_s", s.mean_dt()},
                {"dt_min_s", s.stats().dt_min},
                {"dt_max_s", s.stats().dt_max},
                {"time_s", s.time()},
                {"particles", s.particles.size()},
                {"contacts", s.contact_log().size()},
                {"snapshots", snap},
                {"kinetic_energy_j", s.particles.kinetic_energy()},
                {"rebuilds", s.stats().rebuilds}};
  if (final_state) {
    Rows r;
    r.columns = {"id",     "x_m",      "y_m",      "z_m",      "vx_m_s",    "vy_m_s",
                 "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s", "diameter_m"};
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const auto& x = s.particles.x[i];
      const auto& v = s.particles.v[i];
      const auto& w = s.particles.w[i];
      r.data.push_back(
          {i, x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z(), 2 * s.particles.radius[i]});
    }
    out.tables["dem_particle_row"] = std::move(r);
  }
  if (contacts) {
    Rows r;
    r.columns = {"i", "j", "partner", "t_start_s", "t_end_s", "duration_s", "peak_overlap_m", "peak_force_n"};
    for (const auto& c : s.contact_log())
      r.data.push_back({c.i, c.j, c.j < 0 ? "wall" : "particle", c.t_start, c.t_end, c.t_end - c.t_start,
                        c.peak_overlap, c.peak_force});
    out.tables["dem_contact_row"] = std::move(r);
  }
  return out;
}

}  // namespace dpiflow::impact
