#include "graspmap/io/run_state.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "graspmap/io/mapped_file.hpp"

namespace graspmap::io {

namespace {

constexpr char kMagic[8] = {'G', 'M', 'S', 'T', 'A', 'T', 'E', '\n'};

// The payload's checksum (outputs.md, state.gmstate): four lanes over its
// 64-bit little-endian words, so that the multiplications of a large state
// overlap rather than wait on each other byte by byte; then FNV-1a over
// the lanes' bytes.
uint64_t checksum_of(const char* bytes, size_t from, size_t size) {
  constexpr uint64_t kBasis = 14695981039346656037ull, kPrime = 1099511628211ull;
  uint64_t lane[4] = {kBasis, kBasis, kBasis, kBasis};
  const auto mix = [](uint64_t h, uint64_t w) {
    h = (h ^ w) * kPrime;
    return h ^ (h >> 29);
  };
  const auto word = [&](size_t at) {  // zero past the end
    uint64_t w = 0;
    for (size_t b = 0; b < 8 && at + b < size; ++b) w |= uint64_t(uint8_t(bytes[at + b])) << (8 * b);
    return w;
  };
  size_t at = from;
  for (; size - at >= 32; at += 32)
    for (int l = 0; l < 4; ++l) {
      uint64_t w;
      std::memcpy(&w, bytes + at + 8 * size_t(l), 8);  // x86-64 and aarch64 are little-endian
      lane[l] = mix(lane[l], w);
    }
  for (int l = 0; at < size; ++l, at += 8) lane[l] = mix(lane[l], word(at));
  uint64_t h = kBasis;
  for (uint64_t x : lane)
    for (int b = 0; b < 8; ++b) h = (h ^ uint8_t(x >> (8 * b))) * kPrime;
  return h;
}

void put_u64(std::string& out, uint64_t v) {
  for (int b = 0; b < 8; ++b) out.push_back(char(uint8_t(v >> (8 * b))));
}

void put_var(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(char(uint8_t(v) | 0x80));
    v >>= 7;
  }
  out.push_back(char(uint8_t(v)));
}

// Zigzag: small negative and positive differences alike take one byte.
void put_signed(std::string& out, int64_t v) { put_var(out, (uint64_t(v) << 1) ^ uint64_t(v >> 63)); }

void put_text(std::string& out, const std::string& s) {
  put_var(out, s.size());
  out += s;
}

void put_double(std::string& out, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u64(out, bits);
}

// Sorted runs, each relative to the one before.
void put_runs(std::string& out, const std::vector<VoxelRun>& runs) {
  put_var(out, runs.size());
  VoxelRun prev;
  for (const VoxelRun& r : runs) {
    put_signed(out, int64_t(r.k) - prev.k);
    put_signed(out, int64_t(r.j) - prev.j);
    put_signed(out, int64_t(r.i0) - prev.i0);
    put_var(out, uint64_t(int64_t(r.i1) - r.i0));
    prev = r;
  }
}

// A reader over the payload that refuses to run past its end.
class Cursor {
 public:
  Cursor(const char* bytes, size_t size, size_t at, const std::string& path)
      : b_(bytes), size_(size), at_(at), path_(path) {}
  uint64_t u64() {
    need(8);
    uint64_t v;
    std::memcpy(&v, b_ + at_, 8);  // x86-64 and aarch64 are little-endian
    at_ += 8;
    return v;
  }
  uint64_t var() {
    // Ten bytes hold any 64-bit value: with as many left, no byte needs its
    // own bounds check.
    const size_t room = std::min<size_t>(size_ - at_, 10);
    uint64_t v = 0;
    for (size_t b = 0, shift = 0; b < room && shift < 64; ++b, shift += 7) {
      const uint8_t c = uint8_t(b_[at_ + b]);
      v |= uint64_t(c & 0x7f) << shift;
      if (!(c & 0x80)) {
        at_ += b + 1;
        return v;
      }
    }
    corrupt();
  }
  int64_t signed_var() {
    const uint64_t z = var();
    return int64_t(z >> 1) ^ -int64_t(z & 1);
  }
  // A count of items each at least `min_bytes` long: bounded by what is left.
  uint64_t count(uint64_t min_bytes) {
    const uint64_t n = var();
    if (n > (size_ - at_) / min_bytes) corrupt();
    return n;
  }
  int32_t i32() {
    const int64_t v = signed_var();
    if (v < INT32_MIN || v > INT32_MAX) corrupt();
    return int32_t(v);
  }
  uint32_t u32() {
    const uint64_t v = var();
    if (v > UINT32_MAX) corrupt();
    return uint32_t(v);
  }
  std::string text() {
    const uint64_t n = count(1);
    std::string s(b_ + at_, size_t(n));
    at_ += size_t(n);
    return s;
  }
  double real() {
    const uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  uint8_t byte() {
    need(1);
    return uint8_t(b_[at_++]);
  }
  bool at_end() const { return at_ == size_; }
  size_t at() const { return at_; }
  [[noreturn]] void corrupt() const {
    throw std::runtime_error("state file '" + path_ +
                             "' is truncated or corrupt; rerun `graspmap plan --state` to write it again");
  }

 private:
  void need(size_t n) const {
    if (size_ - at_ < n) corrupt();
  }
  const char* b_;
  size_t size_;
  size_t at_;
  const std::string& path_;
};

}  // namespace

std::string encode_run_state(const RunState& s) {
  std::string out(kMagic, sizeof kMagic);
  put_var(out, s.version);
  const size_t checksum_at = out.size();
  put_u64(out, 0);
  const size_t payload = out.size();
  put_var(out, s.options.size());
  for (const auto& [k, v] : s.options) put_text(out, k), put_text(out, v);
  put_double(out, s.leaf);
  put_runs(out, s.occupied);
  put_var(out, s.rolls);
  put_var(out, s.metrics);
  put_var(out, s.depth_blocks);
  out.push_back(char(s.settled.empty() ? 0 : 1));
  put_var(out, s.voxels.size());
  Index3 last{0, 0, 0};
  for (const Index3& v : s.voxels) {
    put_signed(out, int64_t(v.k) - last.k);
    put_signed(out, int64_t(v.j) - last.j);
    put_signed(out, int64_t(v.i) - last.i);
    last = v;
  }
  for (size_t v = 0; v < s.voxels.size(); ++v) {
    put_double(out, s.normals[v].x), put_double(out, s.normals[v].y), put_double(out, s.normals[v].z);
    out.push_back(char(s.candidate[v]));
  }
  put_runs(out, s.fragile);
  put_var(out, s.fragile_candidates.size());
  out.append(s.fragile_candidates.begin(), s.fragile_candidates.end());
  put_double(out, s.centre_of_mass.x), put_double(out, s.centre_of_mass.y), put_double(out, s.centre_of_mass.z);
  put_double(out, s.radius_of_gyration);
  put_var(out, s.corridor.size());
  for (uint32_t c : s.corridor) put_var(out, c);
  put_var(out, s.metric_terms.size());
  for (const std::vector<double>& m : s.metric_terms) {
    put_var(out, m.size());
    for (double t : m) put_double(out, t);
  }
  for (size_t c = 0; c < s.terms.size(); ++c) {
    for (const TermField& t : term_fields(s.terms[c])) put_var(out, t.value);
    if (!s.settled.empty()) out.push_back(char(s.settled[c]));
    // Most scores of a map are +0: one byte; any other value, its 8 bytes.
    for (const std::vector<double>& m : s.scores) {
      uint64_t bits;
      std::memcpy(&bits, &m[c], sizeof bits);
      out.push_back(char(bits == 0 ? 0 : 1));
      if (bits) put_u64(out, bits);
    }
  }
  const uint64_t h = checksum_of(out.data(), payload, out.size());
  for (int b = 0; b < 8; ++b) out[checksum_at + size_t(b)] = char(uint8_t(h >> (8 * b)));
  return out;
}

namespace {

// One record: its terms, settled flag and scores, as encode_run_state writes them.
void decode_record(Cursor& in, bool settled, uint32_t metrics, ProbeTerms& t, uint8_t& flag, double* scores) {
  for (uint32_t* field : {&t.region_total, &t.region_occupied, &t.collisions, &t.rays, &t.hits, &t.hits_left,
                          &t.hits_right, &t.hits_with_normal})
    *field = in.u32();
  flag = settled ? in.byte() : 0;
  for (uint32_t m = 0; m < metrics; ++m) {
    uint64_t bits = in.byte() ? in.u64() : 0;
    std::memcpy(&scores[m], &bits, sizeof bits);
  }
}

std::vector<VoxelRun> read_runs(Cursor& in) {
  std::vector<VoxelRun> runs(size_t(in.count(4)));
  VoxelRun prev;
  for (VoxelRun& r : runs) {
    r.k = int32_t(prev.k + in.signed_var());
    r.j = int32_t(prev.j + in.signed_var());
    r.i0 = int32_t(prev.i0 + in.signed_var());
    r.i1 = int32_t(r.i0 + int64_t(in.var()));
    prev = r;
  }
  return runs;
}

}  // namespace

struct RunStateOpener {
  static OpenedRunState open(const std::string& path);
};

OpenedRunState RunStateOpener::open(const std::string& path) {
  auto file = std::make_shared<const MappedFile>(path);
  if (!file->ok())
    throw std::runtime_error("cannot open the state file '" + path +
                             "'; --from takes the folder of a `graspmap plan --state` run");
  const char* bytes = file->data();
  const size_t size = file->size();
  if (size < sizeof kMagic || std::memcmp(bytes, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("'" + path + "' is not a graspmap state file; --from takes the folder of a "
                             "`graspmap plan --state` run");
  Cursor head(bytes, size, sizeof kMagic, path);
  OpenedRunState o;
  RunState& s = o.head;
  s.version = head.u32();
  if (s.version != kRunStateVersion)
    throw std::runtime_error("state file '" + path + "' has version " + std::to_string(s.version) +
                             "; this graspmap reads version " + std::to_string(kRunStateVersion) +
                             ": rerun `graspmap plan --state` with this graspmap");
  const uint64_t checksum = head.u64();
  const size_t payload = sizeof kMagic + 1 + 8;  // the version takes one byte while it is below 128
  if (checksum_of(bytes, payload, size) != checksum) head.corrupt();
  Cursor in(bytes, size, payload, path);
  const uint64_t options = in.count(2);
  for (uint64_t o = 0; o < options; ++o) {
    std::string k = in.text();
    s.options.emplace_back(std::move(k), in.text());
  }
  s.leaf = in.real();
  s.occupied = read_runs(in);
  s.rolls = in.u32();
  s.metrics = in.u32();
  s.depth_blocks = in.u32();
  const bool settled = in.byte() != 0;
  // Reserved and appended, not sized first: each page is written once.
  const size_t voxels = size_t(in.count(3));
  s.voxels.reserve(voxels);
  Index3 last{0, 0, 0};
  for (size_t v = 0; v < voxels; ++v) {
    Index3 x;
    x.k = int32_t(last.k + in.signed_var());
    x.j = int32_t(last.j + in.signed_var());
    x.i = int32_t(last.i + in.signed_var());
    s.voxels.push_back(last = x);
  }
  s.normals.reserve(voxels);
  s.candidate.reserve(voxels);
  uint64_t scored = 0;
  for (size_t v = 0; v < voxels; ++v) {
    Vec3& n = s.normals.emplace_back();
    n.x = in.real(), n.y = in.real(), n.z = in.real();
    scored += s.candidate.emplace_back(in.byte()) != 0;
  }
  const uint64_t candidates = scored * s.rolls * s.depth_blocks;  // the records
  if (s.rolls == 0 || s.depth_blocks == 0 || s.depth_blocks > 255 || candidates > size) in.corrupt();  // each takes 8 bytes or more
  s.fragile = read_runs(in);
  s.fragile_candidates.resize(size_t(in.count(1)));
  for (uint8_t& f : s.fragile_candidates) f = in.byte();
  if (!s.fragile_candidates.empty() && s.fragile_candidates.size() != candidates) in.corrupt();
  s.centre_of_mass.x = in.real(), s.centre_of_mass.y = in.real(), s.centre_of_mass.z = in.real();
  s.radius_of_gyration = in.real();
  s.corridor.resize(size_t(in.count(1)));
  for (uint32_t& c : s.corridor) c = in.u32();
  if (!s.corridor.empty() && s.corridor.size() != candidates) in.corrupt();
  s.metric_terms.resize(size_t(in.count(1)));
  if (!s.metric_terms.empty() && s.metric_terms.size() != s.metrics) in.corrupt();
  for (std::vector<double>& m : s.metric_terms) {
    m.resize(size_t(in.count(8)));
    for (double& t : m) t = in.real();
    if (candidates && m.size() % candidates) in.corrupt();
  }
  StateRecords& r = o.records;
  r.file_ = std::move(file);
  r.path_ = path;
  r.at_ = in.at();
  r.count_ = candidates;
  r.metrics_ = s.metrics;
  r.settled_ = settled;
  return o;
}

void StateRecords::read(ProbeTerms& terms, uint8_t& settled, double* scores) {
  Cursor in(file_->data(), file_->size(), at_, path_);
  if (next_ >= count_) in.corrupt();
  decode_record(in, settled_, metrics_, terms, settled, scores);
  at_ = in.at();
  ++next_;
}

void StateRecords::skip() {
  ProbeTerms t;
  uint8_t flag;
  scratch_.resize(metrics_);
  read(t, flag, scratch_.data());
}

void StateRecords::check_end() const {
  Cursor in(file_->data(), file_->size(), at_, path_);
  if (next_ != count_ || !in.at_end()) in.corrupt();
}

OpenedRunState open_run_state(const std::string& path) { return RunStateOpener::open(path); }

RunState read_run_state(const std::string& path) {
  OpenedRunState o = open_run_state(path);
  RunState& s = o.head;
  StateRecords& in = o.records;
  const size_t n = size_t(in.size());
  s.terms.resize(n);
  if (in.has_settled()) s.settled.resize(n);
  s.scores.assign(s.metrics, std::vector<double>(n));
  std::vector<double> scores(s.metrics);
  for (size_t c = 0; c < n; ++c) {
    uint8_t flag;
    in.read(s.terms[c], flag, scores.data());
    if (!s.settled.empty()) s.settled[c] = flag;
    for (uint32_t m = 0; m < s.metrics; ++m) s.scores[m][c] = scores[m];
  }
  in.check_end();
  return std::move(s);
}

}  // namespace graspmap::io
