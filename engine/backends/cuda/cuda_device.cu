// The CUDA device of --backend cuda: the upload into device memory and the
// kernels, each a one-line wrapper of a body in sweep_kernels.hpp (the same
// source the host compiles and CI tests through the emulated device).
// Built with --fmad=false and IEEE division and square root (CMakeLists.txt),
// so every probe term is bit-identical to the CPU's (spec section 7).
#include <cuda_runtime.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "backends/cuda/sweep_device.hpp"

namespace graspmap {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("--backend cuda: ") + what + " failed: " + cudaGetErrorString(e));
}

// One device allocation, freed with its owner.
template <class T>
class DeviceArray {
 public:
  DeviceArray() = default;
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  ~DeviceArray() {
    if (p_) cudaFree(p_);
  }
  void assign(const T* host, uint64_t n) {
    resize(n);
    if (n) check(cudaMemcpy(p_, host, n * sizeof(T), cudaMemcpyHostToDevice), "cudaMemcpy to the device");
  }
  void resize(uint64_t n) {
    if (n <= n_ && p_) return;
    if (p_) cudaFree(p_);
    p_ = nullptr;
    n_ = 0;
    if (n == 0) return;
    check(cudaMalloc(reinterpret_cast<void**>(&p_), n * sizeof(T)), "cudaMalloc");
    n_ = n;
  }
  void to_host(T* host, uint64_t n) const {
    if (n) check(cudaMemcpy(host, p_, n * sizeof(T), cudaMemcpyDeviceToHost), "cudaMemcpy to the host");
  }
  T* get() const { return p_; }

 private:
  T* p_ = nullptr;
  uint64_t n_ = 0;
};

template <class View>
__global__ void candidates_kernel(CandidateArgs<View> a) {
  const uint64_t t = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (t < a.batch.count) candidate_body(a, t);
}

__global__ void dense_surface_kernel(DenseGridView v, uint64_t n, uint64_t* mask) {
  const uint64_t t = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (t < n) dense_surface_body(v, t, mask);
}

__global__ void sparse_surface_kernel(SparseGridView v, uint64_t n, uint64_t* mask) {
  const uint64_t t = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (t < n) sparse_surface_body(v, t, mask);
}

template <class View>
__global__ void normals_kernel(View g, View surf, NormalTables tables, const Index3* voxels, uint64_t first,
                               uint64_t count, uint64_t* rows, normal_detail::Off* pts, Vec3* out) {
  const uint64_t t = uint64_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (t < count) normal_body(g, surf, tables, voxels, first, t, rows, pts, out);
}

constexpr unsigned kBlock = 128;

unsigned blocks_for(uint64_t n) { return unsigned((n + kBlock - 1) / kBlock); }

class CudaDevice final : public SweepDevice {
 public:
  CudaDevice() {
    int n = 0;
    cudaError_t e = cudaGetDeviceCount(&n);
    if (e != cudaSuccess || n == 0)
      throw std::runtime_error(std::string("--backend cuda: no usable CUDA device (cudaGetDeviceCount: ") +
                               (e != cudaSuccess ? cudaGetErrorString(e) : "no device") +
                               "); run on a machine with an NVIDIA GPU and driver, or use --backend cpu");
    check(cudaSetDevice(0), "cudaSetDevice");
    check(cudaGetDeviceProperties(&prop_, 0), "cudaGetDeviceProperties");
  }
  std::string describe() const override {
    char b[256];
    std::snprintf(b, sizeof b, "%s, sm_%d%d, %.1f GiB", prop_.name, prop_.major, prop_.minor,
                  double(prop_.totalGlobalMem) / double(1ull << 30));
    return b;
  }
  uint64_t free_bytes() const override {
    size_t f = 0, t = 0;
    check(cudaMemGetInfo(&f, &t), "cudaMemGetInfo");
    return f;
  }
  void upload(const SweepUpload& u) override {
    u_ = u;
    words_.assign(u.sparse ? u.sparse_view.words : u.dense.words, u.nwords);
    if (u.sparse) top_.assign(u.sparse_view.top, u.ntop);
    if (u.bricks.sat) sat_.assign(u.bricks.sat, u.nsat);
    if (u.surface_voxels) {
      svox_.assign(u.surface_voxels, u.nsurface);
      keys_.assign(u.keys, u.nsurface);
      normals_.assign(u.normals, u.nsurface);
    }
    if (u.voxels) voxels_.assign(u.voxels, u.nvoxels);
    cos_.assign(u.roll_cos.data(), u.roll_cos.size());
    sin_.assign(u.roll_sin.data(), u.roll_sin.size());
    boxes_.assign(&u.boxes, 1);
    if (u.rays.pairs) {
      ray_y_.assign(u.rays.ray_y, u.rays.pairs);
      ray_z_.assign(u.rays.ray_z, u.rays.pairs);
    }
    formula_.assign(u.formula.data(), u.formula.size());
    params_.assign(u.params.data(), u.params.size());
    offset_.assign(u.param_offset.data(), u.param_offset.size());
    p_.words = words_.get();
    p_.top = top_.get();
    p_.sat = sat_.get();
    p_.surface_voxels = svox_.get();
    p_.keys = keys_.get();
    p_.normals = normals_.get();
    p_.voxels = voxels_.get();
    p_.roll_cos = cos_.get();
    p_.roll_sin = sin_.get();
    p_.boxes = boxes_.get();
    p_.ray_y = ray_y_.get();
    p_.ray_z = ray_z_.get();
    p_.formula = formula_.get();
    p_.params = params_.get();
    p_.param_offset = offset_.get();
  }
  void run(uint64_t first, uint64_t count, ProbeTerms* terms, double* scores, gm_ray* rays) override {
    visit_grid_view(u_, p_, [&](const auto& v) { launch(candidate_args(u_, p_, v), first, count, terms, scores, rays); });
  }
  void normals(const NormalTables& t, uint64_t first, uint64_t count, Vec3* out) override {
    if (!mask_ready_) surface_mask();
    if (ball_radius_ != t.r) {  // uploaded once per radius, not per batch
      ball_mask_.assign(t.ball_mask, uint64_t(t.side) * uint64_t(t.side));
      ball_radius_ = t.r;
    }
    NormalTables d = t;
    d.ball_mask = ball_mask_.get();
    nrows_.resize(count * 3 * uint64_t(t.side) * uint64_t(t.side));
    pts_.resize(count * t.ball);
    nout_.resize(count);
    if (count)
      visit_grid_view(u_, p_, [&](const auto& g) {
        auto surf = g;  // the same layout over the surface mask
        surf.words = mask_.get();
        normals_kernel<<<blocks_for(count), kBlock>>>(g, surf, d, svox_.get(), first, count, nrows_.get(), pts_.get(),
                                                      nout_.get());
      });
    check(cudaGetLastError(), "the normal kernel launch");
    check(cudaDeviceSynchronize(), "the normal kernel");
    nout_.to_host(out, count);
  }
  std::vector<uint64_t> surface_mask() override {
    std::vector<uint64_t> mask(u_.nwords, 0u);
    DeviceArray<uint64_t>& m = mask_;
    m.resize(u_.nwords);
    mask_ready_ = true;
    check(cudaMemset(m.get(), 0, u_.nwords * sizeof(uint64_t)), "cudaMemset");
    if (u_.sparse) {
      const uint64_t n = u_.ntop * 64;
      if (n) sparse_surface_kernel<<<blocks_for(n), kBlock>>>(sparse_view_at(u_, p_), n, m.get());
    } else {
      const uint64_t n = u_.nwords;
      if (n) dense_surface_kernel<<<blocks_for(n), kBlock>>>(dense_view_at(u_, p_), n, m.get());
    }
    check(cudaGetLastError(), "the surface kernel launch");
    check(cudaDeviceSynchronize(), "the surface kernel");
    m.to_host(mask.data(), u_.nwords);
    return mask;
  }

 private:
  template <class View>
  void launch(CandidateArgs<View> a, uint64_t first, uint64_t count, ProbeTerms* terms, double* scores,
              gm_ray* rays) {
    terms_.resize(count);
    rays_.resize(count * a.nrays);
    scratch_.resize(count * a.nscratch);
    scores_.resize(count * a.metrics.count);
    a.batch = {first, count, terms_.get(), rays_.get(), scratch_.get(), scores_.get()};
    if (count) candidates_kernel<View><<<blocks_for(count), kBlock>>>(a);
    check(cudaGetLastError(), "the candidate kernel launch");
    check(cudaDeviceSynchronize(), "the candidate kernel");
    terms_.to_host(terms, count);
    scores_.to_host(scores, count * a.metrics.count);
    if (rays) rays_.to_host(rays, count * a.nrays);
  }
  cudaDeviceProp prop_{};
  SweepUpload u_;
  SweepPointers p_;
  DeviceArray<uint64_t> words_, keys_;
  DeviceArray<uint32_t> top_, sat_, voxels_, formula_, offset_;
  DeviceArray<Index3> svox_;
  DeviceArray<Vec3> normals_;
  DeviceArray<double> cos_, sin_, ray_y_, ray_z_, params_, scratch_, scores_;
  DeviceArray<BoxSet> boxes_;
  DeviceArray<ProbeTerms> terms_;
  DeviceArray<gm_ray> rays_;
  // The surface mask (grid layout) and the normal kernel's tables and scratch.
  DeviceArray<uint64_t> mask_, ball_mask_, nrows_;
  bool mask_ready_ = false;
  int ball_radius_ = -1;  // the radius of the ball mask last uploaded
  DeviceArray<normal_detail::Off> pts_;
  DeviceArray<Vec3> nout_;
};

}  // namespace

bool cuda_built() { return true; }

std::unique_ptr<SweepDevice> open_cuda_device() { return std::make_unique<CudaDevice>(); }

}  // namespace graspmap
