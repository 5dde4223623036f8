// The emulated device (GRASPMAP_CUDA_EMULATE=1): the kernel bodies of
// sweep_kernels.hpp run on the host, one OpenMP iteration per thread index,
// exactly as the GPU runs them one thread each.
#include "backends/cuda/sweep_device.hpp"

#include <omp.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace graspmap {

namespace {

// The host emulation: the arrays stay where the upload has them.
class EmulatedDevice final : public SweepDevice {
 public:
  std::string describe() const override { return "emulated on the host (GRASPMAP_CUDA_EMULATE=1)"; }
  uint64_t free_bytes() const override { return uint64_t(1) << 30; }
  void upload(const SweepUpload& u) override {
    u_ = u;
    p_.words = u.sparse ? u.sparse_view.words : u.dense.words;
    p_.top = u.sparse ? u.sparse_view.top : nullptr;
    p_.sat = u.bricks.sat;
    p_.surface_voxels = u.surface_voxels;
    p_.keys = u.keys;
    p_.normals = u.normals;
    p_.voxels = u.voxels;
    p_.roll_cos = u_.roll_cos.data();
    p_.roll_sin = u_.roll_sin.data();
    p_.boxes = &u_.boxes;
    p_.ray_y = u.rays.ray_y;
    p_.ray_z = u.rays.ray_z;
    p_.formula = u_.formula.data();
    p_.params = u_.params.data();
    p_.param_offset = u_.param_offset.data();
  }
  void run(uint64_t first, uint64_t count, ProbeTerms* terms, double* scores, gm_ray* rays) override {
    visit_grid_view(u_, p_, [&](const auto& v) { launch(candidate_args(u_, p_, v), first, count, terms, scores, rays); });
  }
  void normals(const NormalTables& t, uint64_t first, uint64_t count, Vec3* out) override {
    if (mask_.empty()) mask_ = surface_mask();
    std::vector<uint64_t> rows(size_t(count) * 3 * size_t(t.side * t.side));
    std::vector<normal_detail::Off> pts(size_t(count) * t.ball);
    visit_grid_view(u_, p_, [&](const auto& g) {
      auto surf = g;  // the same layout over the surface mask
      surf.words = mask_.data();
#pragma omp parallel for schedule(dynamic, 256)
      for (int64_t i = 0; i < int64_t(count); ++i)
        normal_body(g, surf, t, u_.surface_voxels, first, uint64_t(i), rows.data(), pts.data(), out);
    });
  }
  std::vector<uint64_t> surface_mask() override {
    std::vector<uint64_t> mask(u_.nwords, 0u);
    if (u_.sparse) {
      const SparseGridView v = sparse_view_at(u_, p_);
      const int64_t n = int64_t(u_.ntop) * 64;
#pragma omp parallel for schedule(static)
      for (int64_t t = 0; t < n; ++t) sparse_surface_body(v, uint64_t(t), mask.data());
    } else {
      const DenseGridView v = dense_view_at(u_, p_);
      const int64_t n = int64_t(u_.nwords);
#pragma omp parallel for schedule(static)
      for (int64_t t = 0; t < n; ++t) dense_surface_body(v, uint64_t(t), mask.data());
    }
    return mask;
  }

 private:
  template <class View>
  void launch(CandidateArgs<View> a, uint64_t first, uint64_t count, ProbeTerms* terms, double* scores,
              gm_ray* rays) {
    std::vector<gm_ray> ray_buf(rays ? 0 : size_t(count) * a.nrays);
    std::vector<double> scratch(size_t(count) * a.nscratch);
    a.batch = {first, count, terms, rays ? rays : ray_buf.data(), scratch.data(), scores};
#pragma omp parallel for schedule(dynamic, 64)
    for (int64_t t = 0; t < int64_t(count); ++t) candidate_body(a, uint64_t(t));
  }
  SweepUpload u_;
  SweepPointers p_;
  std::vector<uint64_t> mask_;
};

}  // namespace

std::unique_ptr<SweepDevice> open_emulated_device() { return std::make_unique<EmulatedDevice>(); }

std::unique_ptr<SweepDevice> open_sweep_device() {
  const char* e = std::getenv("GRASPMAP_CUDA_EMULATE");
  if (e && std::strcmp(e, "1") == 0) return open_emulated_device();
  return open_cuda_device();
}

}  // namespace graspmap
