// The mesh voxeliser: exact shell by triangle-box overlap, then a 6-ray parity
// vote at every other voxel centre. See graspmap/io/mesh.hpp for the rule.
//
// Work happens in cell units u = x / h (double), so floor(u) is the spec's
// cell of a point. The parity rays run along grid rows through voxel centres:
// one Embree ray per row and axis collects every crossing of the row (a
// context filter records each hit and rejects it so traversal goes on), and
// the 6 votes of a centre are read off the three rows through it: forward
// parity = crossings before the centre, backward = crossings after it.
#include <embree3/rtcore.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "graspmap/grid.hpp"
#include "graspmap/io/mesh.hpp"

namespace graspmap::io {

bool triangle_box_overlap(const Vec3& c, const Vec3& e, const Vec3& a, const Vec3& b, const Vec3& cc) {
  const Vec3 v[3] = {a - c, b - c, cc - c};
  const Vec3 f[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  // The three box axes.
  for (int ax = 0; ax < 3; ++ax) {
    double mn = std::min(v[0][ax], std::min(v[1][ax], v[2][ax]));
    double mx = std::max(v[0][ax], std::max(v[1][ax], v[2][ax]));
    if (mn > e[ax] || mx < -e[ax]) return false;
  }
  // The triangle's plane.
  Vec3 n = cross(f[0], f[1]);
  double r = e.x * std::fabs(n.x) + e.y * std::fabs(n.y) + e.z * std::fabs(n.z);
  if (std::fabs(dot(n, v[0])) > r) return false;
  // The nine edge x axis directions.
  const Vec3 unit[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Vec3 d = cross(unit[i], f[j]);
      double p0 = dot(d, v[0]), p1 = dot(d, v[1]), p2 = dot(d, v[2]);
      double rr = e.x * std::fabs(d.x) + e.y * std::fabs(d.y) + e.z * std::fabs(d.z);
      if (std::min(p0, std::min(p1, p2)) > rr || std::max(p0, std::max(p1, p2)) < -rr) return false;
    }
  return true;
}

namespace {

struct Bits {
  int64_t n[3] = {0, 0, 0};
  int64_t wpr = 0;  // words per row (rows never share a word)
  std::vector<uint64_t> w;
  size_t row(int64_t j, int64_t k) const { return (size_t(k) * size_t(n[1]) + size_t(j)) * size_t(wpr); }
  bool get(int64_t i, int64_t j, int64_t k) const { return (w[row(j, k) + size_t(i >> 6)] >> (i & 63)) & 1u; }
};

struct Hit {
  float t;
  int8_t sign;
};

struct CollectContext {
  RTCIntersectContext ctx;  // first member: Embree hands this pointer back
  std::vector<Hit>* hits;
  int axis;
};

void collect_hit(const RTCFilterFunctionNArguments* args) {
  auto* c = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    float t = RTCRayN_tfar(args->ray, args->N, i);
    float ng = c->axis == 0 ? RTCHitN_Ng_x(args->hit, args->N, i)
                            : (c->axis == 1 ? RTCHitN_Ng_y(args->hit, args->N, i) : RTCHitN_Ng_z(args->hit, args->N, i));
    if (ng != 0) c->hits->push_back({t, int8_t(ng > 0 ? 1 : -1)});
    args->valid[i] = 0;  // reject: keep traversing, so every crossing is seen
  }
}

// Crossings of every row along one axis, CSR.
struct Rows {
  std::vector<uint64_t> start;  // rows + 1
  std::vector<float> s;         // crossing positions, cell units from the grid's low corner
};

struct EmbreeError {
  std::string msg;
};
void on_embree_error(void* user, RTCError, const char* str) {
  auto* e = static_cast<EmbreeError*>(user);
  if (e->msg.empty()) e->msg = str ? str : "unknown Embree error";
}

}  // namespace

VoxelizeStats voxelize_mesh(const TriMesh& mesh, const VoxelizeOptions& opt,
                            const std::function<void(const Index3&, uint32_t)>& run,
                            std::vector<VoxelLabel>* labels) {
  auto t0 = std::chrono::steady_clock::now();
  const double h = opt.leaf;
  if (!(h > 0 && std::isfinite(h))) throw std::invalid_argument(opt.what + ": leaf size must be finite and > 0");
  VoxelizeStats st;
  st.triangles = mesh.triangles.size();

  // Vertices in cell units; non-degenerate triangles.
  std::vector<Vec3> u(mesh.vertices.size());
  for (size_t v = 0; v < u.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      throw std::runtime_error(opt.what + ": vertex " + std::to_string(v) + " is NaN or infinite");
    u[v] = {p.x / h, p.y / h, p.z / h};
  }
  std::vector<uint32_t> good;
  good.reserve(mesh.triangles.size());
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    if (tr[0] >= u.size() || tr[1] >= u.size() || tr[2] >= u.size())
      throw std::runtime_error(opt.what + ": triangle " + std::to_string(t) + " names a vertex that does not exist");
    Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
    Vec3 f0 = b - a, f1 = c - b, f2 = a - c;
    double scale = dot(f0, f0) + dot(f1, f1) + dot(f2, f2);
    if (!(norm(cross(f0, f1)) > 1e-12 * scale) || scale == 0) {
      ++st.degenerate;
      continue;
    }
    good.push_back(uint32_t(t));
    for (const Vec3& p : {a, b, c})
      for (int ax = 0; ax < 3; ++ax) lo[ax] = std::min(lo[ax], p[ax]), hi[ax] = std::max(hi[ax], p[ax]);
  }
  if (good.empty())
    throw std::runtime_error(opt.what + ": all " + std::to_string(st.triangles) +
                             " triangles are degenerate (zero area); nothing to voxelise");
  int64_t L[3];
  Bits occ;
  for (int ax = 0; ax < 3; ++ax) {
    double l = std::floor(lo[ax]), u1 = std::floor(hi[ax]);
    if (!(l >= -32768 && u1 <= 32767))
      throw std::runtime_error(opt.what + ": at leaf " + num(h) + " m the mesh spans voxel indices " + num(l) + " .. " +
                               num(u1) + " along " + "xyz"[ax] +
                               ", outside the OctoMap key range -32768 .. 32767; use a coarser leaf");
    L[ax] = int64_t(l);
    occ.n[ax] = int64_t(u1) - L[ax] + 1;
  }
  st.nx = occ.n[0], st.ny = occ.n[1], st.nz = occ.n[2];
  occ.wpr = (occ.n[0] + 63) / 64;
  const uint64_t rows_total = uint64_t(occ.n[1] * occ.n[2] + occ.n[0] * occ.n[2] + occ.n[0] * occ.n[1]);
  const uint64_t bitset_bytes = uint64_t(occ.wpr) * uint64_t(occ.n[1]) * uint64_t(occ.n[2]) * 8;
  // Bits + per-row CSR starts + about 4 crossings per row + Embree's BVH (~100 B/triangle).
  // Three bitsets (shell, inside, visited) + per-row CSR + ~4 crossings per row + BVH (~100 B/triangle).
  st.work_bytes = 3 * bitset_bytes + rows_total * (8 + 4 * 4) + uint64_t(good.size()) * 100;
  require_memory(st.work_bytes, opt.what + " at leaf " + num(h) + " m (" + std::to_string(occ.n[0]) + " x " +
                                    std::to_string(occ.n[1]) + " x " + std::to_string(occ.n[2]) +
                                    " voxels to classify)");
  occ.w.assign(bitset_bytes / 8, 0);

  // ---- shell: every cell a triangle overlaps ------------------------------
  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<std::pair<uint64_t, uint32_t>>> lab(opt.want_labels && labels ? nthreads : 0);
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t g = 0; g < int64_t(good.size()); ++g) {
    const uint32_t t = good[size_t(g)];
    const auto& tr = mesh.triangles[t];
    const Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
    const Vec3 n = cross(b - a, c - a);
    int dc = 0;
    if (std::fabs(n.y) > std::fabs(n[dc])) dc = 1;
    if (std::fabs(n.z) > std::fabs(n[dc])) dc = 2;
    const int dp = (dc + 1) % 3, dq = (dc + 2) % 3;
    double tmn[3], tmx[3];
    int64_t c0[3], c1[3];
    for (int ax = 0; ax < 3; ++ax) {
      tmn[ax] = std::min(a[ax], std::min(b[ax], c[ax]));
      tmx[ax] = std::max(a[ax], std::max(b[ax], c[ax]));
      c0[ax] = int64_t(std::floor(tmn[ax]));
      c1[ax] = int64_t(std::floor(tmx[ax]));
    }
    const double d = dot(n, a);
    const Vec3 half{0.5, 0.5, 0.5};
    auto* mine = lab.empty() ? nullptr : &lab[size_t(omp_get_thread_num())];
    for (int64_t ip = c0[dp]; ip <= c1[dp]; ++ip) {
      double p_lo = std::max(double(ip), tmn[dp]), p_hi = std::min(double(ip + 1), tmx[dp]);
      for (int64_t iq = c0[dq]; iq <= c1[dq]; ++iq) {
        double q_lo = std::max(double(iq), tmn[dq]), q_hi = std::min(double(iq + 1), tmx[dq]);
        double cmin = INFINITY, cmax = -INFINITY;
        for (double pp : {p_lo, p_hi})
          for (double qq : {q_lo, q_hi}) {
            double cv = (d - n[dp] * pp - n[dq] * qq) / n[dc];
            cmin = std::min(cmin, cv), cmax = std::max(cmax, cv);
          }
        int64_t k0 = std::max(c0[dc], int64_t(std::floor(cmin - 1e-9))),
                k1 = std::min(c1[dc], int64_t(std::floor(cmax + 1e-9)));
        for (int64_t ic = k0; ic <= k1; ++ic) {
          int64_t idx[3];
          idx[dp] = ip, idx[dq] = iq, idx[dc] = ic;
          Vec3 centre{double(idx[0]) + 0.5, double(idx[1]) + 0.5, double(idx[2]) + 0.5};
          if (!triangle_box_overlap(centre, half, a, b, c)) continue;
          int64_t li = idx[0] - L[0], lj = idx[1] - L[1], lk = idx[2] - L[2];
          uint64_t* word = &occ.w[occ.row(lj, lk) + size_t(li >> 6)];
          __atomic_fetch_or(word, uint64_t(1) << (li & 63), __ATOMIC_RELAXED);
          if (mine)
            mine->push_back({(uint64_t(lk) * uint64_t(occ.n[1]) + uint64_t(lj)) * uint64_t(occ.n[0]) + uint64_t(li),
                             mesh.material.empty() ? 0u : mesh.material[t]});
        }
      }
    }
  }
  for (uint64_t wd : occ.w) st.shell += uint64_t(__builtin_popcountll(wd));
  auto since = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  st.seconds_shell = since(t0);
  auto t1 = std::chrono::steady_clock::now();

  // ---- inside: 6-ray parity vote at voxel centres --------------------------
  if (opt.fill) {
    EmbreeError eerr;
    RTCDevice dev = rtcNewDevice(nullptr);
    if (!dev) throw std::runtime_error(opt.what + ": cannot start Embree");
    rtcSetDeviceErrorFunction(dev, on_embree_error, &eerr);
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), good.size() * 3));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), good.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom), rtcReleaseScene(scene), rtcReleaseDevice(dev);
      throw std::runtime_error(opt.what + ": Embree could not allocate the mesh: " + eerr.msg);
    }
    // Own copy of each triangle's corners, relative to the grid's low corner
    // (small numbers keep float error small).
    for (size_t g = 0; g < good.size(); ++g) {
      const auto& tr = mesh.triangles[good[g]];
      for (int v = 0; v < 3; ++v)
        for (int ax = 0; ax < 3; ++ax) vb[9 * g + 3 * v + ax] = float(u[tr[v]][ax] - double(L[ax]));
      ib[3 * g] = unsigned(3 * g), ib[3 * g + 1] = unsigned(3 * g + 1), ib[3 * g + 2] = unsigned(3 * g + 2);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    if (!eerr.msg.empty()) {
      rtcReleaseScene(scene), rtcReleaseDevice(dev);
      throw std::runtime_error(opt.what + ": Embree failed: " + eerr.msg);
    }
    Rows rows[3];
    const int64_t* n = occ.n;
    for (int a = 0; a < 3; ++a) {
      // Row r = (index along b) + n[b] * (index along c), b the faster: x before z
      // for the y rows, so that the vote below walks every row table in order.
      const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
      const int64_t nr = n[b] * n[c];
      Rows& R = rows[a];
      R.start.assign(size_t(nr) + 1, 0);
      std::vector<std::vector<float>> parts(static_cast<size_t>(nthreads));
      // Merge tolerance for coincident hits (a shared edge seen twice), in cell units.
      const float tol = float(1e-6 * double(n[a] + 2) + 1e-5);
#pragma omp parallel
      {
        std::vector<Hit> hits;
        CollectContext cc;
        rtcInitIntersectContext(&cc.ctx);
        cc.ctx.filter = collect_hit;
        cc.hits = &hits;
        cc.axis = a;
        std::vector<float>& out = parts[size_t(omp_get_thread_num())];
#pragma omp for schedule(static)
        for (int64_t r = 0; r < nr; ++r) {
          const int64_t ibb = r % n[b], icc = r / n[b];
          RTCRayHit rh;
          float org[3], dir[3] = {0, 0, 0};
          org[a] = -1.0f, org[b] = float(ibb) + 0.5f, org[c] = float(icc) + 0.5f;
          dir[a] = 1.0f;
          rh.ray.org_x = org[0], rh.ray.org_y = org[1], rh.ray.org_z = org[2];
          rh.ray.dir_x = dir[0], rh.ray.dir_y = dir[1], rh.ray.dir_z = dir[2];
          rh.ray.tnear = 0.0f;
          rh.ray.tfar = float(n[a] + 2);
          rh.ray.time = 0, rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          hits.clear();
          rtcIntersect1(scene, &cc.ctx, &rh);
          std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
          uint32_t cnt = 0;
          for (size_t s = 0; s < hits.size();) {
            size_t e = s;
            bool pos = false, neg = false;
            while (e < hits.size() && hits[e].t - hits[s].t <= tol) {
              (hits[e].sign > 0 ? pos : neg) = true;
              ++e;
            }
            if (pos != neg) out.push_back(hits[s].t - 1.0f), ++cnt;  // one crossing; both signs: a touch
            s = e;
          }
          R.start[size_t(r) + 1] = cnt;
        }
      }
      for (size_t r = 1; r < R.start.size(); ++r) R.start[r] += R.start[r - 1];
      R.s.reserve(size_t(R.start.back()));
      for (auto& p : parts) R.s.insert(R.s.end(), p.begin(), p.end()), std::vector<float>().swap(p);
    }
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
    st.seconds_rays = since(t1);
    auto t2 = std::chrono::steady_clock::now();

    const int need = opt.votes_needed;
    uint64_t inside = 0;
    Bits ins;  // centres voted inside (not shell)
    ins.n[0] = occ.n[0], ins.n[1] = occ.n[1], ins.n[2] = occ.n[2], ins.wpr = occ.wpr;
    ins.w.assign(occ.w.size(), 0);
#pragma omp parallel reduction(+ : inside)
    {
      std::vector<uint64_t> cy(static_cast<size_t>(n[0]));
#pragma omp for schedule(dynamic, 1)
      for (int64_t k = 0; k < n[2]; ++k) {
        std::fill(cy.begin(), cy.end(), 0);
        for (int64_t j = 0; j < n[1]; ++j) {
          const size_t rx = size_t(j + n[1] * k);
          const float* X = rows[0].s.data() + rows[0].start[rx];
          const uint64_t nX = rows[0].start[rx + 1] - rows[0].start[rx];
          uint64_t px = 0;
          const uint64_t* rowbits = &occ.w[occ.row(j, k)];
          uint64_t* insbits = &ins.w[ins.row(j, k)];
          const float jc = float(j) + 0.5f, kc = float(k) + 0.5f;
          for (int64_t i = 0; i < n[0]; ++i) {
            const float ic = float(i) + 0.5f;
            while (px < nX && X[px] < ic) ++px;
            const size_t ry = size_t(i + n[0] * k);
            const uint64_t y0 = rows[1].start[ry], nY = rows[1].start[ry + 1] - y0;
            uint64_t& py = cy[size_t(i)];
            while (py < nY && rows[1].s[y0 + py] < jc) ++py;
            if ((rowbits[i >> 6] >> (i & 63)) & 1u) continue;  // shell already
            const size_t rz = size_t(i + n[0] * j);
            const float* Z = rows[2].s.data() + rows[2].start[rz];
            const uint64_t nZ = rows[2].start[rz + 1] - rows[2].start[rz];
            const uint64_t pz = uint64_t(std::lower_bound(Z, Z + nZ, kc) - Z);
            int votes = int(px & 1) + int((nX - px) & 1) + int(py & 1) + int((nY - py) & 1) + int(pz & 1) +
                        int((nZ - pz) & 1);
            if (votes >= need) {
              insbits[i >> 6] |= uint64_t(1) << (i & 63);
              ++inside;
            }
          }
        }
      }
    }
    st.seconds_vote = since(t2);
    auto t3 = std::chrono::steady_clock::now();

    // ---- enclosure: drop inside regions that are open to the sky -----------
    // The parity vote also calls inside the concave side of an open bowl or
    // dish (5 of its 6 axis rays cross the sheet once). Such a region sees
    // open sky: for each of its voxels, count the directions of the 26 lattice
    // directions in which no shell voxel lies before the grid ends; a
    // 6-connected inside region whose mean count exceeds `max_sky` is dropped.
    // A solid with small holes sees the sky only through them (a mean near 0).
    // Then enclosed pockets (where overlapping or nested parts make the parity
    // even) are filled: whatever the exterior cannot reach, with the shell and
    // the kept inside voxels as walls.
    {
      const int64_t W = occ.wpr;
      const uint64_t tail = (n[0] & 63) ? ((uint64_t(1) << (n[0] & 63)) - 1) : ~uint64_t(0);
      Bits ext;
      ext.n[0] = n[0], ext.n[1] = n[1], ext.n[2] = n[2], ext.wpr = W;
      ext.w.assign(occ.w.size(), 0);
      std::vector<uint64_t> fr(static_cast<size_t>(W)), e(static_cast<size_t>(W));
      auto free_row = [&](int64_t j, int64_t k) {
        const uint64_t* o = &occ.w[occ.row(j, k)];
        const uint64_t* in = &ins.w[ins.row(j, k)];
        for (int64_t w = 0; w < W; ++w) fr[size_t(w)] = ~(o[w] | in[w]);
        fr[size_t(W - 1)] &= tail;
      };
      auto bit_at = [](const uint64_t* r, int64_t i) { return (r[i >> 6] >> (i & 63)) & 1u; };
      // Within each run of free voxels that holds an exterior one, all are exterior.
      auto fill_runs = [&]() {
        int64_t i = 0;
        while (i < n[0]) {
          int64_t wi = i >> 6;
          uint64_t word = fr[size_t(wi)] & (~uint64_t(0) << (i & 63));
          while (word == 0 && ++wi < W) word = fr[size_t(wi)];
          if (word == 0) break;
          int64_t s0 = wi * 64 + __builtin_ctzll(word);
          wi = s0 >> 6;
          uint64_t inv = ~fr[size_t(wi)] & (~uint64_t(0) << (s0 & 63));
          while (inv == 0 && ++wi < W) inv = ~fr[size_t(wi)];
          int64_t e0 = std::min(inv == 0 ? W * 64 : wi * 64 + __builtin_ctzll(inv), n[0]);
          bool any = false;
          for (int64_t w = s0 >> 6; w <= (e0 - 1) >> 6 && !any; ++w) {
            uint64_t m = ~uint64_t(0);
            if (w == (s0 >> 6)) m &= ~uint64_t(0) << (s0 & 63);
            if (w == ((e0 - 1) >> 6) && (e0 & 63)) m &= (uint64_t(1) << (e0 & 63)) - 1;
            any = (e[size_t(w)] & m) != 0;
          }
          if (any)
            for (int64_t w = s0 >> 6; w <= (e0 - 1) >> 6; ++w) e[size_t(w)] |= fr[size_t(w)];  // the run, and only it
          i = e0;
        }
      };
      auto flood = [&]() {  // exterior: free voxels 6-connected to the border
        std::fill(ext.w.begin(), ext.w.end(), 0);
        for (int pass = 0; pass < 1000; ++pass) {
          bool changed = false;
          const bool fwd = (pass % 2) == 0;
          for (int64_t kk = 0; kk < n[2]; ++kk)
            for (int64_t jj = 0; jj < n[1]; ++jj) {
              const int64_t k = fwd ? kk : n[2] - 1 - kk, j = fwd ? jj : n[1] - 1 - jj;
              free_row(j, k);
              uint64_t* er = &ext.w[ext.row(j, k)];
              const bool border = j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1;
              for (int64_t w = 0; w < W; ++w) e[size_t(w)] = er[w];
              if (border) {
                for (int64_t w = 0; w < W; ++w) e[size_t(w)] |= fr[size_t(w)];
              } else {
                if (bit_at(fr.data(), 0)) e[0] |= 1u;
                if (bit_at(fr.data(), n[0] - 1)) e[size_t((n[0] - 1) >> 6)] |= uint64_t(1) << ((n[0] - 1) & 63);
                const int64_t dj = fwd ? -1 : 1, dk = fwd ? -1 : 1;
                const uint64_t* a1 = &ext.w[ext.row(j + dj, k)];
                const uint64_t* a2 = &ext.w[ext.row(j, k + dk)];
                for (int64_t w = 0; w < W; ++w) e[size_t(w)] |= (a1[w] | a2[w]) & fr[size_t(w)];
                if (pass > 0) {  // the other two neighbours, known from the previous sweep
                  const uint64_t* b1 = &ext.w[ext.row(j - dj, k)];
                  const uint64_t* b2 = &ext.w[ext.row(j, k - dk)];
                  for (int64_t w = 0; w < W; ++w) e[size_t(w)] |= (b1[w] | b2[w]) & fr[size_t(w)];
                }
              }
              fill_runs();
              for (int64_t w = 0; w < W; ++w)
                if (e[size_t(w)] != er[w]) er[w] = e[size_t(w)], changed = true;
            }
          if (!changed && pass > 0) break;
        }
      };
      auto bit = [](const Bits& bb, int64_t i, int64_t j, int64_t k) {
        return (bb.w[bb.row(j, k) + size_t(i >> 6)] >> (i & 63)) & 1u;
      };
      auto clr = [](Bits& bb, int64_t i, int64_t j, int64_t k) {
        bb.w[bb.row(j, k) + size_t(i >> 6)] &= ~(uint64_t(1) << (i & 63));
      };
      // Sky: in how many of 26 directions (the 13 lattice lines through a voxel,
      // both ways) an inside voxel sees no shell voxel before the grid ends.
      // Per line, the first and last step holding a shell voxel.
      struct LineDir {
        int d[3];
        int act[3], na = 0, ina[2], ni = 0;
        int64_t radix[3];
        std::vector<uint16_t> lo, hi;
      };
      std::vector<LineDir> dirs;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            int dd[3] = {dx, dy, dz};
            int first = dx != 0 ? dx : (dy != 0 ? dy : dz);
            if (first <= 0) continue;  // 13 canonical directions
            LineDir ld;
            for (int a = 0; a < 3; ++a) {
              ld.d[a] = dd[a];
              if (dd[a] != 0) ld.act[ld.na++] = a;
              else ld.ina[ld.ni++] = a;
            }
            int64_t lines = 1;
            int r = 0;
            for (int x = 1; x < ld.na; ++x) ld.radix[r] = n[ld.act[x]] + n[ld.act[0]] - 1, lines *= ld.radix[r++];
            for (int x = 0; x < ld.ni; ++x) ld.radix[r] = n[ld.ina[x]], lines *= ld.radix[r++];
            ld.lo.assign(size_t(lines), 0xFFFF);
            ld.hi.assign(size_t(lines), 0);
            dirs.push_back(std::move(ld));
          }
      auto line_of = [&](const LineDir& ld, int64_t i, int64_t j, int64_t k, int64_t& t) {
        const int64_t p[3] = {i, j, k};
        int64_t q[3];
        t = INT64_MAX;
        for (int x = 0; x < ld.na; ++x) {
          int a = ld.act[x];
          q[x] = ld.d[a] > 0 ? p[a] : n[a] - 1 - p[a];
          t = std::min(t, q[x]);
        }
        int64_t id = 0, r = 0;
        for (int x = 1; x < ld.na; ++x) id = id * ld.radix[r++] + (q[x] - q[0] + n[ld.act[0]] - 1);
        for (int x = 0; x < ld.ni; ++x) id = id * ld.radix[r++] + p[ld.ina[x]];
        return size_t(id);
      };
      for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j)
          for (int64_t w = 0; w < W; ++w) {
            uint64_t sb = occ.w[occ.row(j, k) + size_t(w)];
            while (sb) {
              int64_t i = w * 64 + __builtin_ctzll(sb);
              sb &= sb - 1;
              for (LineDir& ld : dirs) {
                int64_t t;
                size_t id = line_of(ld, i, j, k, t);
                if (ld.lo[id] == 0xFFFF || uint16_t(t) < ld.lo[id]) ld.lo[id] = uint16_t(t);
                if (uint16_t(t) > ld.hi[id]) ld.hi[id] = uint16_t(t);
              }
            }
          }
      auto sky_of = [&](int64_t i, int64_t j, int64_t k) {
        int open = 0;
        for (const LineDir& ld : dirs) {
          int64_t t;
          size_t id = line_of(ld, i, j, k, t);
          if (ld.lo[id] == 0xFFFF) open += 2;
          else open += int(t > int64_t(ld.hi[id])) + int(t < int64_t(ld.lo[id]));
        }
        return open;
      };
      std::vector<std::array<int32_t, 3>> comp, stack;
      std::vector<std::array<int32_t, 3>> keep;  // kept inside voxels, set into occ at the end
      for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j)
          for (int64_t w = 0; w < W; ++w)
            while (uint64_t todo = ins.w[ins.row(j, k) + size_t(w)]) {
              int64_t i0 = w * 64 + __builtin_ctzll(todo);
              comp.clear();
              stack.clear();
              stack.push_back({int32_t(i0), int32_t(j), int32_t(k)});
              clr(ins, i0, j, k);
              uint64_t sky_total = 0;
              while (!stack.empty()) {
                auto c = stack.back();
                stack.pop_back();
                comp.push_back(c);
                sky_total += uint64_t(sky_of(c[0], c[1], c[2]));
                for (int ax = 0; ax < 3; ++ax)
                  for (int sgn : {-1, 1}) {
                    int64_t q[3] = {c[0], c[1], c[2]};
                    q[ax] += sgn;
                    if (q[ax] < 0 || q[ax] >= n[ax]) continue;
                    if (bit(ins, q[0], q[1], q[2])) {
                      clr(ins, q[0], q[1], q[2]);
                      stack.push_back({int32_t(q[0]), int32_t(q[1]), int32_t(q[2])});
                    }
                  }
              }
              if (double(sky_total) > opt.max_sky * double(comp.size())) {
                inside -= comp.size();
                st.open_regions += 1;
                st.open_voxels += comp.size();
              } else {
                keep.insert(keep.end(), comp.begin(), comp.end());
              }
            }
      for (const auto& c : keep) occ.w[occ.row(c[1], c[2]) + size_t(c[0] >> 6)] |= uint64_t(1) << (c[0] & 63);
      // Enclosed pockets (overlapping or nested parts make the parity even
      // there): whatever the exterior cannot reach, with the shell and the kept
      // inside voxels as walls, is solid.
      flood();
      for (int64_t k = 0; k < n[2]; ++k)
        for (int64_t j = 0; j < n[1]; ++j) {
          uint64_t* o = &occ.w[occ.row(j, k)];
          const uint64_t* x = &ext.w[ext.row(j, k)];
          for (int64_t w = 0; w < W; ++w) {
            uint64_t add = ~(o[w] | x[w]) & (w == W - 1 ? tail : ~uint64_t(0));
            if (add) o[w] |= add, st.pocket_voxels += uint64_t(__builtin_popcountll(add));
          }
        }
      inside += st.pocket_voxels;
    }
    st.seconds_enclosure = since(t3);
    st.inside = inside;
  }
  st.occupied = st.shell + st.inside;

  // ---- emit runs in spec order --------------------------------------------
  for (int64_t k = 0; k < occ.n[2]; ++k)
    for (int64_t j = 0; j < occ.n[1]; ++j) {
      const uint64_t* rb = &occ.w[occ.row(j, k)];
      int64_t i = 0;
      while (i < occ.n[0]) {
        // next set bit
        int64_t wi = i >> 6;
        uint64_t word = rb[wi] & (~uint64_t(0) << (i & 63));
        while (word == 0 && ++wi < occ.wpr) word = rb[wi];
        if (word == 0) break;
        int64_t s = wi * 64 + __builtin_ctzll(word);
        if (s >= occ.n[0]) break;
        // next clear bit
        wi = s >> 6;
        uint64_t inv = ~rb[wi] & (~uint64_t(0) << (s & 63));
        while (inv == 0 && ++wi < occ.wpr) inv = ~rb[wi];
        int64_t e = inv == 0 ? occ.wpr * 64 : wi * 64 + __builtin_ctzll(inv);
        e = std::min(e, occ.n[0]);
        run(Index3{int32_t(s + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, uint32_t(e - s));
        i = e;
      }
    }

  if (labels && opt.want_labels) {
    std::vector<std::pair<uint64_t, uint32_t>> all;
    for (auto& p : lab) all.insert(all.end(), p.begin(), p.end()), std::vector<std::pair<uint64_t, uint32_t>>().swap(p);
    std::sort(all.begin(), all.end());
    labels->clear();
    for (size_t q = 0; q < all.size(); ++q) {
      if (q > 0 && all[q].first == all[q - 1].first) continue;
      uint64_t li = all[q].first;
      int64_t i = int64_t(li % uint64_t(occ.n[0]));
      int64_t j = int64_t((li / uint64_t(occ.n[0])) % uint64_t(occ.n[1]));
      int64_t k = int64_t(li / (uint64_t(occ.n[0]) * uint64_t(occ.n[1])));
      labels->push_back({Index3{int32_t(i + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, all[q].second});
    }
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace graspmap::io
