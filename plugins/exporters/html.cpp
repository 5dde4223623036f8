// Exporter: map.html, one self-contained page that opens offline in any
// browser: the mapped voxels coloured by score (three.js, inlined), orbit
// and zoom, a threshold slider, the best grasps listed and drawn (the probe
// terms of the one clicked), per-roll scores of a clicked voxel; with plan
// --calibration also p_success on hover and click, and a colouring by it;
// with --approach-clearance the failed corridors, with --approach-cone and
// --reach the filters and the voxels they removed; a view whose grasps are a
// route (graspmap route) gives route.html, its steps joined. three.js
// comes from the npm registry at configure time (plugins/CMakeLists.txt) and
// is compiled into this module together with the page template
// (viewer.html), so nothing is read at run time and nothing is fetched when
// the page opens. The map travels as compact typed arrays
// (viewer_buffers.hpp; docs/outputs.md, "map.html and the pictures").
#include <nlohmann/json.hpp>

#include "exporter_common.hpp"
#include "viewer_buffers.hpp"

// The page template and three.min.js, as bytes of this module.
#define GM_INCBIN(NAME, PATH)                                                       \
  __asm__(".section .rodata\n.balign 16\n.type " #NAME ", @object\n" #NAME ":\n"   \
          ".incbin \"" PATH "\"\n.byte 0\n.size " #NAME ", .-" #NAME "\n.previous\n")
GM_INCBIN(gm_three_js, GRASPMAP_THREE_JS_PATH);
GM_INCBIN(gm_viewer_html, GRASPMAP_VIEWER_HTML_PATH);
extern "C" const char gm_three_js[];
extern "C" const char gm_viewer_html[];

namespace {

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

void replace_once(std::string& s, const std::string& what, const std::string& with) {
  size_t at = s.find(what);
  if (at == std::string::npos) throw std::runtime_error("the page template lacks " + what + " (internal error)");
  s.replace(at, what.size(), with);
}

int export_html(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  return graspmap::exporters::guarded("html exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    using nlohmann::ordered_json;
    ordered_json d;
    d["source"] = v->source;
    d["name"] = graspmap::exporters::source_name(v->source);
    d["leaf"] = v->leaf;
    d["surface_voxels"] = v->surface_voxels;
    d["occupied_voxels"] = v->occupied_voxels;
    d["candidates"] = v->candidates_evaluated;
    d["gripper"] = {{"name", v->gripper_name},
                    {"width", v->gripper_width},
                    {"depth", v->gripper_depth},
                    {"thickness", v->gripper_thickness}};
    ordered_json params = ordered_json::object();
    for (size_t i = 0; i < v->metric_param_count; ++i) params[v->metric_params[i].name] = v->metric_params[i].value;
    d["metric"] = {{"name", v->metric_name}, {"id", v->metric_id}, {"params", params}};
    d["rolls"] = v->rolls;
    d["voxel_count"] = v->voxel_count;
    const uint8_t* grasp_fragile = graspmap::exporters::grasp_fragile(v);
    const bool calibrated = graspmap::exporters::has_p_success(v);
    // The map's arrays (viewer_buffers.hpp); fragile voxels are shown grey,
    // p_success (plan --calibration) on hover, click and as a colouring.
    graspmap::exporters::ViewerBuffers buffers = graspmap::exporters::viewer_buffers(
        v, graspmap::exporters::voxel_fragile(v), calibrated ? v->p_success : nullptr);
    d["buffers"] = buffers.index;
    const uint32_t computed = graspmap::exporters::terms_computed(v);
    ordered_json gs = ordered_json::array();
    for (size_t i = 0; i < v->grasp_count; ++i) {
      const gm_grasp_view& g = v->grasps[i];
      auto a3 = [](const double* x) { return ordered_json::array({x[0], x[1], x[2]}); };
      // Only the terms the run computed (grasps.json's `terms`): an absent
      // term is not a 0.
      ordered_json terms = ordered_json::object();
      for (const graspmap::TermField& t : graspmap::term_fields(graspmap::exporters::terms_of_view(g)))
        if (computed & t.bit) terms[t.name] = t.value;
      if (grasp_fragile) terms["fragile"] = grasp_fragile[i] == 1;
      if (const uint32_t* c = graspmap::exporters::grasp_corridor(v)) terms["corridor_collisions"] = c[i];
      gs.push_back({{"rank", g.rank},
                    {"score", g.score},
                    {"map_index", g.map_index},
                    {"voxel", {g.voxel[0], g.voxel[1], g.voxel[2]}},
                    {"position", a3(g.position)},
                    {"approach", a3(g.approach)},
                    {"closing", a3(g.closing)},
                    {"binormal", a3(g.binormal)},
                    {"roll_deg", g.roll_deg},
                    {"terms", terms}});
      if (calibrated) gs.back()["p_success"] = v->grasp_p_success[i];
    }
    d["grasps"] = gs;
    // The layers of a plan's reach (viewer.html): the corridor's failures,
    // the filters' shapes and the voxels they removed, a route's steps.
    if (graspmap::exporters::has_corridor(v))
      d["corridor"] = {{"clearance", v->approach_clearance}, {"failed", v->corridor_candidates_failed}};
    if (graspmap::exporters::has_filters(v)) {
      ordered_json f = ordered_json::object();
      auto a3 = [](const double* x) { return ordered_json::array({x[0], x[1], x[2]}); };
      if (v->has_approach_cone)
        f["cone"] = {{"axis", a3(v->approach_cone_axis)}, {"degrees", v->approach_cone_deg},
                     {"filtered", v->approach_cone_filtered}};
      if (v->has_reach)
        f["reach"] = {{"centre", a3(v->reach_centre)}, {"radius", v->reach_radius}, {"filtered", v->reach_filtered}};
      f["filtered_voxels"] = v->filtered_voxel_count;
      d["filters"] = f;
    }
    const bool route = graspmap::exporters::grasps_are_route(v);
    if (route) d["route"] = true;
    std::string data = d.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    // Inside <script>: no "</" may end the element early.
    for (size_t at = 0; (at = data.find("</", at)) != std::string::npos; at += 3) data.replace(at, 2, "<\\/");
    // Filled from the last mark to the first, so that no inserted text can
    // hold a mark still to be found.
    std::string page = gm_viewer_html;
    replace_once(page, "/*GM_DATA*/", data);
    replace_once(page, "GM_BUFFERS", graspmap::exporters::base64(buffers.bytes));
    replace_once(page, "/*GM_THREE_JS*/", std::string("/* three.js " GRASPMAP_THREE_VERSION " (MIT) */\n") + gm_three_js);
    replace_once(page, "GM_TITLE", html_escape(graspmap::exporters::source_name(v->source) + ", " + v->metric_name));
    graspmap::exporters::write_output(out, route ? "route.html" : "map.html", page);
  });
}

}  // namespace

GM_DEFINE_EXPORTER("export-html", "html", "map.html",
                   "an interactive 3D viewer in one self-contained HTML file (three.js inlined)", export_html)
