// `graspmap plugins`, `graspmap grippers`, `graspmap info`.
#include <cmath>
#include <cstdio>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/plan/mass_summary.hpp"
#include "graspmap/plan/plan.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/sweep.hpp"
#include "request.hpp"

namespace graspmap::app {

static std::string needs_text(uint32_t n) {
  std::string s;
  auto add = [&](uint32_t bit, const char* name) {
    if (n & bit) s += (s.empty() ? "" : ",") + std::string(name);
  };
  add(GM_NEEDS_REGION, "region");
  add(GM_NEEDS_BODY, "body");
  add(GM_NEEDS_RAYS, "rays");
  add(GM_NEEDS_NORMALS, "normals");
  add(GM_NEEDS_CONTACTS, "contacts");
  return s;
}

int run_plugins(const std::vector<std::string>& dirs) {
  PluginRegistry reg;
  reg.discover(dirs);
  std::printf("searched, in order:\n");
  for (const std::string& d : reg.searched()) std::printf("  %s\n", d.c_str());
  std::printf("\nmetrics:\n");
  for (const LoadedPlugin& p : reg.plugins())
    if (const gm_metric* m = p.metric()) {
      const uint32_t gpu = p.gpu_formula();  // --backend cuda: on the device, or scored on the host
      std::printf("  %-28s id %d  v%s  needs %s  %s\n      %s\n      params:", p.name, m->id,
                  p.version, needs_text(m->needs).c_str(),
                  gpu ? ("gpu M" + std::to_string(gpu)).c_str() : "cpu only", p.path.c_str());
      for (uint32_t i = 0; i < m->param_count; ++i)
        std::printf(" %s=%s", m->params[i].name, number_text(m->params[i].default_value).c_str());
      if (m->term_count) {
        std::printf("\n      terms:");
        for (uint32_t t = 0; t < m->term_count; ++t) std::printf(" %s", m->term_names[t]);
      }
      std::printf("\n");
    }
  std::printf("\nreaders:\n");
  for (const LoadedPlugin& p : reg.plugins())
    if (const gm_reader* r = p.reader())
      std::printf("  %-28s v%s  reads %s%s%s\n      %s\n", p.name, p.version,
                  r->extensions && *r->extensions ? r->extensions : "",
                  r->prefixes && *r->prefixes && r->extensions && *r->extensions ? " " : "",
                  r->prefixes ? r->prefixes : "", p.path.c_str());
  std::printf("\nexporters (plan --formats; all by default):\n");
  for (const LoadedPlugin* p : reg.exporters()) {
    const gm_exporter* x = p->exporter();
    std::printf("  %-28s v%s  format %-5s writes %s\n      %s\n", p->name, p->version, x->format,
                x->files ? x->files : "", p->path.c_str());
  }
  if (!reg.notes().empty()) {
    std::printf("\nrefused or ignored:\n");
    for (const PluginNote& n : reg.notes()) std::printf("  %s: %s\n", n.path.c_str(), n.message.c_str());
  }
  return 0;
}

int run_grippers() {
  std::printf("presets (metres; `simple` and `yumi` bodies are one voxel of the target's leaf h):\n");
  for (const std::string& n : gripper_preset_names()) {
    Gripper g = gripper_preset(n, 0.01);
    std::printf("  %-14s W %-7s D %-7s T %-7s %zu body boxes  %s\n", n.c_str(), number_text(g.width).c_str(),
                number_text(g.depth).c_str(), number_text(g.thickness).c_str(), g.body.size(),
                gripper_preset_summary(n).c_str());
  }
  std::printf("\nor a JSON file: {\"name\": ..., \"region\": {\"width\": W, \"depth\": D, \"thickness\": T},\n"
              "                \"body\": [{\"min\": [x,y,z], \"max\": [x,y,z]}, ...]}  (docs/grippers.md)\n"
              "or a voxel model: {\"name\": ..., \"voxel_model\": \"model.bt\" (or .binvox),\n"
              "                \"graspable_box\": {\"min\": [x,y,z], \"max\": [x,y,z]}}  (docs/grippers.md)\n");
  return 0;
}

namespace {

std::string vec_text(const Vec3& v) {
  return "(" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + ")";
}

// The occupied voxels as a rigid body (mass_properties.hpp, mass_summary.hpp).
void print_mass_properties(const MassProperties& m, const RunOptions& o) {
  const double density = std::isnan(o.mass) ? o.density : m.mass / m.volume;
  std::printf("volume        %s m^3\n", number_text(m.volume).c_str());
  std::printf("mass          %s kg (density %s kg/m^3%s)\n", number_text(m.mass).c_str(), number_text(density).c_str(),
              std::isnan(o.mass) ? "" : ", from --mass");
  std::printf("centre of mass %s m\n", vec_text(m.centre_of_mass).c_str());
  for (int r = 0; r < 3; ++r)
    std::printf("%s [%s %s %s]%s\n", r == 0 ? "inertia      " : "             ", number_text(m.inertia[r][0] + 0.0).c_str(),
                number_text(m.inertia[r][1] + 0.0).c_str(), number_text(m.inertia[r][2] + 0.0).c_str(),
                r == 0 ? " kg m^2 about the centre of mass" : "");
  const PrincipalInertia p = principal_inertia(m);
  for (int a = 0; a < 3; ++a)
    std::printf("%s %s kg m^2 about %s\n", a == 0 ? "principal    " : "             ",
                number_text(p.moments[size_t(a)]).c_str(), vec_text(p.axes[size_t(a)]).c_str());
}

}  // namespace

int run_info(const RunOptions& o) {
  start_run(o);
  CommandObserver observer(o.quiet);
  Planner planner(plan_request(o, false), command_hooks(observer));
  planner.prepare();
  const PreparedPlan& job = planner.prepared();
  const PreparedTarget& t = job.target;
  const double h = t.leaf;
  const GridShape& s = t.grid.shape();
  Index3 lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{INT32_MIN, INT32_MIN, INT32_MIN};
  for (const Index3& v : t.surface.voxels) {
    lo = {std::min(lo.i, v.i), std::min(lo.j, v.j), std::min(lo.k, v.k)};
    hi = {std::max(hi.i, v.i), std::max(hi.j, v.j), std::max(hi.k, v.k)};
  }
  const uint64_t ns = t.surface.voxels.size(), cands = ns * o.rolls;
  // Surface: index, key, normal; per candidate: terms and one score per metric.
  const uint64_t surface_bytes = ns * (sizeof(Index3) + 8 + sizeof(Vec3));
  const uint64_t sweep_bytes = cands * (sizeof(ProbeTerms) + 8);
  std::printf("target        %s (reader %s)\n", t.source.c_str(), t.reader.c_str());
  std::printf("resolution    %s m\n", exact_text(h).c_str());
  std::printf("occupied      %llu voxels\n", (unsigned long long)t.occupied);
  std::printf("surface       %llu voxels\n", (unsigned long long)ns);
  std::printf("bounding box  index [%d %d %d] .. [%d %d %d]\n", lo.i, lo.j, lo.k, hi.i, hi.j, hi.k);
  std::printf("              metres [%s %s %s] .. [%s %s %s]\n", number_text(lo.i * h).c_str(), number_text(lo.j * h).c_str(),
              number_text(lo.k * h).c_str(), number_text((hi.i + 1) * h).c_str(), number_text((hi.j + 1) * h).c_str(),
              number_text((hi.k + 1) * h).c_str());
  print_mass_properties(job.mass, o);
  const Gripper& gr = job.gripper;
  std::printf("gripper       %s (W %s, D %s, T %s m), %zu body boxes%s\n", gr.name.c_str(), number_text(gr.width).c_str(),
              number_text(gr.depth).c_str(), number_text(gr.thickness).c_str(), gr.body.size(),
              job.gripper_model.empty() ? "" : ("; " + job.gripper_model).c_str());
  const LayoutPlan& L = t.layout;
  std::printf("grid          %lld x %lld x %lld voxels with a %d-voxel margin for %s: %s %s\n",
              (long long)s.nx, (long long)s.ny, (long long)s.nz, grid_margin(job.gripper, h, o.standoff),
              job.gripper.name.c_str(), layout_name(t.grid.layout()), format_bytes(t.grid.bytes()).c_str());
  std::printf("layout        %s\n", describe_layout(L).c_str());
  std::printf("              dense grid %s, sparse grid %s (%llu bricks of 64x8x8 voxels)\n",
              format_bytes(L.dense_grid).c_str(), format_bytes(L.sparse_grid).c_str(), (unsigned long long)L.bricks);
  const uint64_t need = t.grid.layout() == GridLayout::Sparse ? L.sparse_need : L.dense_need;
  std::printf("plan needs    about %s (grid and surface mask %s, surface %s, %llu candidates x %u rolls: %s per metric)\n",
              format_bytes(need + surface_bytes + sweep_bytes).c_str(), format_bytes(need).c_str(),
              format_bytes(surface_bytes).c_str(), (unsigned long long)ns, o.rolls,
              format_bytes(sweep_bytes).c_str());
  std::printf("available     %s%s\n", format_bytes(available_memory_bytes()).c_str(),
              memory_budget_is_set() ? (", budget " + format_bytes(memory_budget_bytes()) + " (--max-memory)").c_str() : "");
  return 0;
}

}  // namespace graspmap::app
