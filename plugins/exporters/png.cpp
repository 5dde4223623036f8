// Exporter: map.png (isometric) and map_front.png, map_side.png, map_top.png,
// rendered headless by ray casting the mapped surface voxels
// (io/voxel_raycast.hpp) with an orthographic camera, each ray cast from the
// depth where the voxels' splatted shadows say it can first meet one
// (io/ortho_starts.hpp), none where no shadow covers it: each voxel face coloured
// by its map value through viridis (io/colormap.cpp) and shaded by the
// face's angle to the view, the best grasps drawn as gripper outlines (palm,
// jaws, closing arrows; dimmed where the surface hides them) and, so that
// they can be found at any scale, as numbered markers of a fixed size in
// pixels, a colour bar with its scale, and a title line with the target's
// file name (not its path), gripper, metric and resolution. Text is drawn with FreeType from DejaVu Sans (GRASPMAP_FONT
// names another .ttf); without a font the pictures are written without text.
// A view whose grasps are a re-grasp route (graspmap route) gives route.png
// alone: the isometric picture with the route's grasps joined in order.
#include <ft2build.h>
#include FT_FREETYPE_H

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>

#include "exporter_common.hpp"
#include "graspmap/io/colormap.hpp"
#include "graspmap/io/ortho_starts.hpp"
#include "graspmap/io/png_write.hpp"
#include "graspmap/io/voxel_raycast.hpp"

namespace {

using graspmap::Vec3;
using graspmap::io::RayHit;
using graspmap::io::VoxelScene;
using RGB = std::array<uint8_t, 3>;

constexpr int kWidth = 1280, kHeight = 900;           // whole picture
constexpr int kTitle = 62;                            // title band
constexpr int kBar = 150;                             // colour-bar band on the right
constexpr int kRenderW = kWidth - kBar, kRenderH = kHeight - kTitle;
const RGB kBackground{250, 250, 250};
const RGB kRankOne{228, 26, 28}, kRankOther{255, 127, 0};  // outside viridis

struct Canvas {
  int w, h;
  std::vector<uint8_t> rgb;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(size_t(w_) * size_t(h_) * 3) {}
  void blend(int x, int y, RGB c, double a) {
    if (x < 0 || y < 0 || x >= w || y >= h || a <= 0) return;
    if (a > 1) a = 1;
    uint8_t* p = &rgb[(size_t(y) * size_t(w) + size_t(x)) * 3];
    for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(p[k] * (1 - a) + c[size_t(k)] * a));
  }
  void set(int x, int y, RGB c) { blend(x, y, c, 1); }
  void fill(int x0, int y0, int x1, int y1, RGB c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) set(x, y, c);
  }
};

// FreeType text, or nothing when no font can be opened.
class Text {
 public:
  Text() {
    const char* env = std::getenv("GRASPMAP_FONT");
    const char* candidates[] = {env, "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                "/usr/share/fonts/TTF/DejaVuSans.ttf", "/usr/local/share/fonts/DejaVuSans.ttf"};
    if (FT_Init_FreeType(&lib_)) return;
    for (const char* c : candidates)
      if (c && *c && !FT_New_Face(lib_, c, 0, &face_)) {
        ok_ = true;
        break;
      }
  }
  ~Text() {
    if (face_) FT_Done_Face(face_);
    if (lib_) FT_Done_FreeType(lib_);
  }
  bool ok() const { return ok_; }
  // Draws ASCII `s` with its baseline at y; returns the advance in pixels.
  int draw(Canvas* cv, int x, int y, const std::string& s, int px, RGB colour) {
    if (!ok_) return 0;
    FT_Set_Pixel_Sizes(face_, 0, FT_UInt(px));
    int pen = x;
    for (unsigned char ch : s) {
      if (FT_Load_Char(face_, ch, FT_LOAD_RENDER)) continue;
      FT_GlyphSlot g = face_->glyph;
      if (cv)
        for (unsigned r = 0; r < g->bitmap.rows; ++r)
          for (unsigned c = 0; c < g->bitmap.width; ++c)
            cv->blend(pen + g->bitmap_left + int(c), y - g->bitmap_top + int(r), colour,
                      g->bitmap.buffer[r * unsigned(g->bitmap.pitch) + c] / 255.0);
      pen += int(g->advance.x >> 6);
    }
    return pen - x;
  }
  int width(const std::string& s, int px) { return draw(nullptr, 0, 0, s, px, {0, 0, 0}); }

 private:
  FT_Library lib_ = nullptr;
  FT_Face face_ = nullptr;
  bool ok_ = false;
};

Vec3 unit(Vec3 a) { return graspmap::normalized(a); }

using Camera = graspmap::io::OrthoCamera;

// Fits the projected voxels (centres, grown by half a voxel diagonal) into the render area.
Camera fit(const gm_run_view* v, const VoxelScene& scene, Vec3 towards_eye, Vec3 up) {
  Camera c;
  c.width = kRenderW, c.height = kRenderH;
  c.z = unit(-1.0 * towards_eye);
  Vec3 u = up - graspmap::dot(up, c.z) * c.z;
  c.y = unit(-1.0 * u);
  c.x = graspmap::cross(c.y, c.z);
  Vec3 lo = scene.lo(), hi = scene.hi();
  Vec3 mid = 0.5 * (lo + hi);
  const double h = v->leaf, grow = 0.87 * h;
  double ux0 = 1e300, ux1 = -1e300, uy0 = 1e300, uy1 = -1e300;
  for (size_t n = 0; n < v->voxel_count; ++n) {
    Vec3 p{(v->voxels[3 * n] + 0.5) * h, (v->voxels[3 * n + 1] + 0.5) * h, (v->voxels[3 * n + 2] + 0.5) * h};
    double a = graspmap::dot(p - mid, c.x), b = graspmap::dot(p - mid, c.y);
    ux0 = std::min(ux0, a - grow), ux1 = std::max(ux1, a + grow), uy0 = std::min(uy0, b - grow),
    uy1 = std::max(uy1, b + grow);
  }
  c.centre = mid + (0.5 * (ux0 + ux1)) * c.x + (0.5 * (uy0 + uy1)) * c.y;
  c.s = std::max((ux1 - ux0) / (kRenderW * 0.9), (uy1 - uy0) / (kRenderH * 0.9));
  if (!(c.s > 0)) c.s = h / 4;
  c.far = graspmap::norm(hi - lo) + h;
  return c;
}

// A line with a round-ish pen; `depth` at both ends for the occlusion test.
void line(Canvas& cv, const std::vector<double>& zbuf, double u0, double v0, double t0, double u1, double v1,
          double t1, double pen, RGB c, double slack) {
  double len = std::hypot(u1 - u0, v1 - v0);
  int steps = std::max(1, int(std::ceil(len * 2)));
  for (int n = 0; n <= steps; ++n) {
    double f = double(n) / steps, u = u0 + f * (u1 - u0), v = v0 + f * (v1 - v0), t = t0 + f * (t1 - t0);
    int iu = int(std::floor(u)), iv = int(std::floor(v));
    double a = 1;
    if (iu >= 0 && iv >= 0 && iu < kRenderW && iv < kRenderH && t > zbuf[size_t(iv) * kRenderW + size_t(iu)] + slack)
      a = 0.35;  // behind the surface
    int r = int(std::ceil(pen));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        double d = std::hypot(iu + dx + 0.5 - u, iv + dy + 0.5 - v);
        if (d <= pen) cv.blend(iu + dx, iv + dy + kTitle, c, a * std::min(1.0, pen + 0.5 - d));
      }
  }
}

// Where the rank labels go: beside their grasp, rank by rank, in the first
// spot around it that overlaps no label placed before (rings of 8 spots).
struct Marker {
  double u = 0, v = 0;   // the grasp's origin, render pixels
  double lu = 0, lv = 0;  // the label's centre
};
constexpr double kLabelW = 26, kLabelH = 19, kRingR = 9;

std::vector<Marker> place_markers(const std::vector<std::pair<double, double>>& at) {
  std::vector<Marker> out;
  auto free_at = [&](double u, double v) {
    if (u < kLabelW / 2 || v < kLabelH / 2 || u > kRenderW - kLabelW / 2 || v > kRenderH - kLabelH / 2) return false;
    for (const Marker& m : out)
      if (std::fabs(m.lu - u) < kLabelW + 2 && std::fabs(m.lv - v) < kLabelH + 2) return false;
    return true;
  };
  for (const auto& [u, v] : at) {
    Marker m{u, v, u + 20, v - 18};
    for (int ring = 1; ring < 16 && !free_at(m.lu, m.lv); ++ring)
      for (int s = 0; s < 8; ++s) {
        const double a = std::atan2(1.0, 1.0) * (s - 1);
        const double lu = u + 26.0 * ring * std::cos(a), lv = v - 21.0 * ring * std::sin(a);
        if (free_at(lu, lv)) {
          m.lu = lu, m.lv = lv;
          break;
        }
      }
    out.push_back(m);
  }
  return out;
}

// A ring at the grasp, a leader line to the label, and the label: the rank
// in white on the marker's colour.
void draw_marker(Canvas& cv, Text& text, const Marker& m, int rank, RGB colour) {
  const RGB edge{20, 20, 20};
  auto plot = [&](double u, double v, double pen, RGB c) {
    int r = int(std::ceil(pen));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        double d = std::hypot(dx, dy);
        if (d <= pen) cv.blend(int(std::floor(u)) + dx, int(std::floor(v)) + dy + kTitle, c, std::min(1.0, pen + 0.5 - d));
      }
  };
  const double len = std::hypot(m.lu - m.u, m.lv - m.v);
  for (int n = 0; n <= int(len); ++n) {
    const double f = len > 0 ? n / len : 0, u = m.u + f * (m.lu - m.u), v = m.v + f * (m.lv - m.v);
    plot(u, v, 1.6, edge);
    plot(u, v, 0.8, colour);
  }
  for (int n = 0; n < 96; ++n) {
    const double a = n * (8 * std::atan2(1.0, 1.0) / 96);
    plot(m.u + kRingR * std::cos(a), m.v + kRingR * std::sin(a), 2.4, edge);
  }
  for (int n = 0; n < 96; ++n) {
    const double a = n * (8 * std::atan2(1.0, 1.0) / 96);
    plot(m.u + kRingR * std::cos(a), m.v + kRingR * std::sin(a), 1.4, colour);
  }
  const int x0 = int(std::lround(m.lu - kLabelW / 2)), y0 = int(std::lround(m.lv - kLabelH / 2)) + kTitle;
  cv.fill(x0, y0, x0 + int(kLabelW), y0 + int(kLabelH), edge);
  cv.fill(x0 + 1, y0 + 1, x0 + int(kLabelW) - 1, y0 + int(kLabelH) - 1, colour);
  const std::string label = std::to_string(rank);
  const int px = label.size() > 2 ? 11 : 14;
  text.draw(&cv, x0 + int(kLabelW) / 2 - text.width(label, px) / 2, y0 + int(kLabelH) / 2 + px / 2 - 1, label, px,
            {255, 255, 255});
}

// Draws `s` at the largest size from `px` down to 11 that fits `room`
// pixels, cut with "..." where even that does not fit.
void draw_fitted(Canvas& cv, Text& text, int x, int y, std::string s, int px, int room, RGB colour) {
  while (px > 11 && text.width(s, px) > room) --px;
  if (text.width(s, px) > room) {
    while (!s.empty() && text.width(s + "...", px) > room) s.pop_back();
    s += "...";
  }
  text.draw(&cv, x, y, s, px, colour);
}

struct View {
  const char* file;
  const char* label;
  Vec3 towards_eye, up;
};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string render(const gm_run_view* v, const VoxelScene& scene, const View& view, Text& text) {
  Canvas cv(kWidth, kHeight);
  cv.fill(0, 0, kWidth, kHeight, kBackground);
  std::vector<double> zbuf(size_t(kRenderW) * kRenderH, std::numeric_limits<double>::infinity());
  if (!scene.empty()) {
    const Camera cam = fit(v, scene, view.towards_eye, view.up);
    const double zc[3] = {cam.z.x, cam.z.y, cam.z.z};
    const uint8_t* fragile = graspmap::exporters::voxel_fragile(v);  // grey, outside the score colours
    const std::vector<double> start = graspmap::io::ortho_start_depths(cam, v->voxels, v->voxel_count, v->leaf);
#pragma omp parallel for schedule(dynamic, 8)
    for (int y = 0; y < kRenderH; ++y)
      for (int x = 0; x < kRenderW; ++x) {
        const double t_start = start[size_t(y) * kRenderW + size_t(x)];
        if (!std::isfinite(t_start)) continue;  // no voxel's shadow covers the pixel
        RayHit hit = scene.cast(cam.origin(x + 0.5, y + 0.5), cam.z, t_start);
        if (!hit.hit) continue;
        zbuf[size_t(y) * kRenderW + size_t(x)] = hit.t;
        RGB c = fragile && fragile[hit.index]
                    ? RGB{graspmap::io::kFragileGrey, graspmap::io::kFragileGrey, graspmap::io::kFragileGrey}
                    : graspmap::io::viridis(v->value[hit.index]);
        double shade = 0.4 + 0.6 * std::fabs(zc[hit.axis]);
        RGB s{uint8_t(std::lround(c[0] * shade)), uint8_t(std::lround(c[1] * shade)),
              uint8_t(std::lround(c[2] * shade))};
        uint8_t* p = &cv.rgb[(size_t(y + kTitle) * kWidth + size_t(x)) * 3];
        p[0] = s[0], p[1] = s[1], p[2] = s[2];
      }
    // The best grasps, last rank first so that rank 1 is on top.
    const double W = v->gripper_width, D = v->gripper_depth, slack = 2 * v->leaf;
    const bool route = graspmap::exporters::grasps_are_route(v);
    // A route's steps: its grasps' origins joined in order, under the outlines.
    for (size_t g = 1; route && g < v->grasp_count; ++g) {
      double u0, v0, t0, u1, v1, t1;
      cam.project(graspmap::exporters::vec_of(v->grasps[g - 1].position), &u0, &v0, &t0);
      cam.project(graspmap::exporters::vec_of(v->grasps[g].position), &u1, &v1, &t1);
      line(cv, zbuf, u0, v0, t0, u1, v1, t1, 3.4, {20, 20, 20}, slack);
      line(cv, zbuf, u0, v0, t0, u1, v1, t1, 2.2, {231, 41, 138}, slack);
    }
    for (size_t g = v->grasp_count; g-- > 0;) {
      const gm_grasp_view& gr = v->grasps[g];
      Vec3 o = graspmap::exporters::vec_of(gr.position), ax = graspmap::exporters::vec_of(gr.closing),
           ay = graspmap::exporters::vec_of(gr.approach);
      auto P = [&](double lx, double ly) { return o + lx * ax + ly * ay; };
      const std::pair<Vec3, Vec3> segs[] = {
          {P(-W / 2, 0), P(W / 2, 0)},                  // palm
          {P(-W / 2, 0), P(-W / 2, D)},                 // left jaw
          {P(W / 2, 0), P(W / 2, D)},                   // right jaw
          {P(0, 0), P(0, -D / 2)},                      // wrist
          {P(-W / 2, D / 2), P(-W / 6, D / 2)},         // closing arrows
          {P(-W / 6, D / 2), P(-W / 4, D / 2 + D / 8)},
          {P(-W / 6, D / 2), P(-W / 4, D / 2 - D / 8)},
          {P(W / 2, D / 2), P(W / 6, D / 2)},
          {P(W / 6, D / 2), P(W / 4, D / 2 + D / 8)},
          {P(W / 6, D / 2), P(W / 4, D / 2 - D / 8)},
      };
      RGB colour = g == 0 ? kRankOne : kRankOther;
      for (const auto& sg : segs) {
        double u0, v0, t0, u1, v1, t1;
        cam.project(sg.first, &u0, &v0, &t0);
        cam.project(sg.second, &u1, &v1, &t1);
        line(cv, zbuf, u0, v0, t0, u1, v1, t1, 2.6, {20, 20, 20}, slack);
        line(cv, zbuf, u0, v0, t0, u1, v1, t1, 1.4, colour, slack);
      }
    }
    std::vector<std::pair<double, double>> origins;
    for (size_t g = 0; g < v->grasp_count; ++g) {
      double u, w, t;
      cam.project(graspmap::exporters::vec_of(v->grasps[g].position), &u, &w, &t);
      origins.push_back({u, w});
    }
    const std::vector<Marker> markers = place_markers(origins);
    for (size_t g = markers.size(); g-- > 0;)
      draw_marker(cv, text, markers[g], v->grasps[g].rank, g == 0 ? kRankOne : kRankOther);
  } else {
    text.draw(&cv, 40, kTitle + 60, "no mapped voxel", 20, {60, 60, 60});
  }
  // Colour bar with its scale.
  const int bx0 = kRenderW + 40, bx1 = bx0 + 26, by0 = kTitle + 70, by1 = kHeight - 60;
  for (int y = by0; y < by1; ++y) {
    RGB c = graspmap::io::viridis(double(by1 - 1 - y) / double(by1 - 1 - by0));
    for (int x = bx0; x < bx1; ++x) cv.set(x, y, c);
  }
  for (int x = bx0 - 1; x <= bx1; ++x) cv.set(x, by0 - 1, {40, 40, 40}), cv.set(x, by1, {40, 40, 40});
  for (int y = by0 - 1; y <= by1; ++y) cv.set(bx0 - 1, y, {40, 40, 40}), cv.set(bx1, y, {40, 40, 40});
  for (int n = 0; n <= 4; ++n) {
    int y = by1 - 1 - int(std::lround((by1 - 1 - by0) * n / 4.0));
    for (int x = bx1; x < bx1 + 6; ++x) cv.set(x, y, {40, 40, 40});
    text.draw(&cv, bx1 + 9, y + 5, fmt(n / 4.0), 14, {40, 40, 40});
  }
  text.draw(&cv, kRenderW + 20, by0 - 34, "map score", 15, {30, 30, 30});
  text.draw(&cv, kRenderW + 20, by0 - 16, "(max over rolls)", 12, {90, 90, 90});
  // Title.
  std::string metric = v->metric_name + std::string(v->metric_id ? " (" + std::to_string(v->metric_id) + ")" : "");
  std::string line1 = graspmap::exporters::source_name(v->source) + "  |  gripper " + v->gripper_name +
                      "  |  metric " + metric + "  |  leaf " + fmt(v->leaf) + " m";
  const std::string drawn =
      graspmap::exporters::grasps_are_route(v)
          ? "route of " + std::to_string(v->grasp_count) + " grasps joined in magenta, numbered (1: the start, red)"
          : "best " + std::to_string(v->grasp_count) + " grasps, numbered (rank 1 red; outlines dimmed where hidden)";
  std::string line2 = std::string(view.label) + " view  |  " + std::to_string(v->voxel_count) + " surface voxels, " +
                      std::to_string(v->rolls) + " rolls  |  " + drawn;
  draw_fitted(cv, text, 16, 27, line1, 19, kWidth - 32, {20, 20, 20});
  draw_fitted(cv, text, 16, 50, line2, 14, kWidth - 32, {80, 80, 80});
  for (int x = 0; x < kWidth; ++x) cv.set(x, kTitle - 1, {210, 210, 210});
  return graspmap::io::encode_png_rgb(kWidth, kHeight, cv.rgb);
}

int export_png(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  return graspmap::exporters::guarded("png exporter", err, err_len, [&] {
    graspmap::exporters::check_view(v);
    std::vector<graspmap::Index3> voxels;
    voxels.reserve(v->voxel_count);
    for (size_t i = 0; i < v->voxel_count; ++i) voxels.push_back({v->voxels[3 * i], v->voxels[3 * i + 1], v->voxels[3 * i + 2]});
    VoxelScene scene(voxels, v->leaf);
    Text text;
    const View views[] = {
        {"map.png", "isometric", {1, -1.3, 0.9}, {0, 0, 1}},
        {"map_front.png", "front (from -y)", {0, -1, 0}, {0, 0, 1}},
        {"map_side.png", "side (from +x)", {1, 0, 0}, {0, 0, 1}},
        {"map_top.png", "top (from +z)", {0, 0, 1}, {0, 1, 0}},
    };
    if (graspmap::exporters::grasps_are_route(v)) {
      const View route{"route.png", "isometric", views[0].towards_eye, views[0].up};
      graspmap::exporters::write_output(out, route.file, render(v, scene, route, text));
      return;
    }
    for (const View& view : views) graspmap::exporters::write_output(out, view.file, render(v, scene, view, text));
  });
}

}  // namespace

GM_DEFINE_EXPORTER("export-png", "png", "map.png, map_front.png, map_side.png, map_top.png (a route: route.png)",
                   "pictures of the map rendered headless: viridis surface, best grasps, colour bar, title",
                   export_png)
