// kd_knn store; see kd_knn_store.h.
#include "stores/kd_knn/kd_knn_store.h"

#include <flann/flann.hpp>
#include <nanoflann.hpp>

#include <chrono>
#include <stdexcept>

#include "stores/common/density_estimate.h"
#include "tracer/core/parallel.h"

namespace octgi {
namespace {

struct Cloud {
  const big_vector<vec3>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using NanoIndex = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, std::uint32_t>;

// k nearest within a radius into caller memory, for FLANN's virtual ResultSet interface.
class BoundedKnn : public flann::ResultSet<float> {
 public:
  BoundedKnn(Neighbour* out, int k, float max_d2) : out_(out), k_(k), worst_(max_d2) {}
  bool full() const override { return count_ == k_; }
  void addPoint(float d2, size_t index) override {
    if (d2 >= worst_) return;
    if (count_ < k_) {
      out_[count_++] = {d2, static_cast<std::uint32_t>(index)};
      std::push_heap(out_, out_ + count_);
    } else {
      std::pop_heap(out_, out_ + count_);
      out_[count_ - 1] = {d2, static_cast<std::uint32_t>(index)};
      std::push_heap(out_, out_ + count_);
    }
    if (count_ == k_) worst_ = out_[0].d2;
  }
  float worstDist() const override { return worst_; }
  int count() const { return count_; }

 private:
  Neighbour* out_;
  int k_;
  int count_ = 0;
  float worst_;
};

thread_local std::vector<Neighbour> tls_neighbours;

}  // namespace

struct KdKnnStore::External {
  big_vector<vec3> points;  // input order
  Cloud cloud{&points};
  std::unique_ptr<NanoIndex> nano;
  std::unique_ptr<flann::KDTreeSingleIndex<flann::L2_Simple<float>>> flann;
};

KdKnnStore::KdKnnStore() = default;
KdKnnStore::~KdKnnStore() = default;
KdKnnStore::KdKnnStore(KdKnnStore&&) noexcept = default;
KdKnnStore& KdKnnStore::operator=(KdKnnStore&&) noexcept = default;

BuildStats KdKnnStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                             const BuildContext& ctx) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  params_ = params;
  bool ok;
  kernel_ = parse_kernel(params.filter, ok);
  const float radius = knn_radius(scene, params);
  max_d2_ = radius * radius;
  engine_ = params.engine == "own" ? 0 : params.engine == "nanoflann" ? 1 : 2;
  const int threads = ctx.thread_count();
  big_vector<vec3> pts(photons.size());
  for (std::size_t i = 0; i < photons.size(); ++i) pts[i] = photons[i].position;
  external_.reset();
  tree_ = PhotonKdTree{};
  if (engine_ == 0) {
    original_ = tree_.build(pts, threads);
  } else {
    external_ = std::make_unique<External>();
    external_->points = std::move(pts);
    original_.resize(photons.size());
    for (std::size_t i = 0; i < original_.size(); ++i) original_[i] = static_cast<std::uint32_t>(i);
    if (!photons.empty()) {
      if (engine_ == 1) {
        external_->nano = std::make_unique<NanoIndex>(3, external_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
      } else {
        flann::Matrix<float> data(reinterpret_cast<float*>(external_->points.data()), external_->points.size(), 3);
        external_->flann = std::make_unique<flann::KDTreeSingleIndex<flann::L2_Simple<float>>>(
            data, flann::KDTreeSingleIndexParams(10, true));
        external_->flann->buildIndex();
      }
    }
  }
  normals_.resize(photons.size());
  powers_.resize(photons.size());
  for (std::size_t i = 0; i < photons.size(); ++i) {
    normals_[i] = photons[original_[i]].normal;
    powers_[i] = photons[original_[i]].power;
  }
  BuildStats s;
  s.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.photons_stored = photons.size();
  s.memory_bytes = memory_bytes();
  return s;
}

std::size_t KdKnnStore::memory_bytes() const {
  std::size_t bytes = normals_.size() * (sizeof(vec3) + sizeof(Rgb));
  if (engine_ == 0) return bytes + tree_.memory_bytes();
  bytes += original_.size() * sizeof(std::uint32_t);
  if (external_) {
    bytes += external_->points.size() * sizeof(vec3);
    if (external_->nano) bytes += external_->nano->usedMemory(*external_->nano);
    if (external_->flann) bytes += external_->flann->usedMemory();
  }
  return bytes;
}

int KdKnnStore::gather(const vec3& x, int k, Neighbour* out) const {
  if (normals_.empty()) return 0;
  if (engine_ == 0) return tree_.knn(x, k, max_d2_, out);
  if (engine_ == 1) {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(static_cast<std::uint32_t>(k));
    thread_local std::vector<std::uint32_t> idx;
    thread_local std::vector<float> d2;
    if (idx.size() < static_cast<std::size_t>(k)) idx.resize(k), d2.resize(k);
    rs.init(idx.data(), d2.data());
    d2[k - 1] = max_d2_;  // prune at the radius cap, as the other engines do
    external_->nano->findNeighbors(rs, &x.x, nanoflann::SearchParams());
    int n = static_cast<int>(rs.size());
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (d2[i] < max_d2_) out[m++] = {d2[i], idx[i]};
    return m;
  }
  BoundedKnn rs(out, k, max_d2_);
  external_->flann->findNeighbors(rs, &x.x, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
  return rs.count();
}

Rgb KdKnnStore::irradiance(const vec3& x, const vec3& n) const {
  auto& buf = tls_neighbours;
  if (buf.size() < static_cast<std::size_t>(params_.k)) buf.resize(params_.k);
  const int count = gather(x, params_.k, buf.data());
  return knn_estimate(buf.data(), count, params_.k, max_d2_, n, params_.normal_cos, params_.min_photons, kernel_,
                      params_.cone_k, [&](std::uint32_t j) { return normals_[j]; },
                      [&](std::uint32_t j) { return powers_[j]; });
}

Rgb KdKnnStore::irradiance_without(const vec3& x, const vec3& n, std::uint32_t photon) const {
  auto& buf = tls_neighbours;
  const int k = params_.k;
  if (buf.size() < static_cast<std::size_t>(k) + 1) buf.resize(k + 1);
  int count = gather(x, k + 1, buf.data());
  // Drop the photon itself; when it is not among them (a coincident twin won the tie), the
  // farthest, so that k remain either way.
  int drop = -1;
  for (int i = 0; i < count; ++i)
    if (original_[buf[i].index] == photon) drop = i;
  if (drop < 0 && count == k + 1)
    drop = static_cast<int>(std::max_element(buf.begin(), buf.begin() + count) - buf.begin());
  if (drop >= 0) buf[drop] = buf[--count];
  return knn_estimate(buf.data(), count, k, max_d2_, n, params_.normal_cos, params_.min_photons, kernel_,
                      params_.cone_k, [&](std::uint32_t j) { return normals_[j]; },
                      [&](std::uint32_t j) { return powers_[j]; });
}

float KdKnnStore::kernel_radius_at(const vec3& x) const {
  auto& buf = tls_neighbours;
  if (buf.size() < static_cast<std::size_t>(params_.k)) buf.resize(params_.k);
  return std::sqrt(knn_radius2(buf.data(), gather(x, params_.k, buf.data()), params_.k, max_d2_));
}

std::vector<std::uint32_t> KdKnnStore::neighbours(const vec3& x, int k) const {
  std::vector<Neighbour> buf(k);
  int count = gather(x, k, buf.data());
  std::sort(buf.begin(), buf.begin() + count);
  std::vector<std::uint32_t> out;
  for (int i = 0; i < count; ++i) out.push_back(original_[buf[i].index]);
  return out;
}

}  // namespace octgi
