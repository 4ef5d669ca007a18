#include "tvcbf/hull/convex_hull.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <unordered_map>

#include <Eigen/Dense>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

// qhull's messages, captured in memory (qhull writes them to a FILE*).
class MemoryStream {
 public:
  MemoryStream() : file_(open_memstream(&buffer_, &size_)) {}
  ~MemoryStream() {
    if (file_ != nullptr) std::fclose(file_);
    std::free(buffer_);
  }
  MemoryStream(const MemoryStream&) = delete;
  MemoryStream& operator=(const MemoryStream&) = delete;
  FILE* file() const { return file_; }
  std::string FirstLine() {
    if (file_ == nullptr) return {};
    std::fflush(file_);
    std::string s(buffer_ == nullptr ? "" : buffer_, size_);
    const size_t nl = s.find('\n');
    return nl == std::string::npos ? s : s.substr(0, nl);
  }

 private:
  char* buffer_ = nullptr;
  size_t size_ = 0;
  FILE* file_;
};

// Distance from p to the convex polygon `poly` (cyclic order) with unit normal n.
double DistanceToPolygon(const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& n, const Eigen::Vector3d& p) {
  double c = 0;
  for (const auto& v : poly) c += n.dot(v);
  c /= static_cast<double>(poly.size());
  const double h = n.dot(p) - c;
  const Eigen::Vector3d q = p - h * n;
  bool pos = true, neg = true;
  const size_t k = poly.size();
  for (size_t i = 0; i < k; ++i) {
    const double s = n.dot((poly[(i + 1) % k] - poly[i]).cross(q - poly[i]));
    pos = pos && s >= 0;
    neg = neg && s <= 0;
  }
  if (pos || neg) return std::abs(h);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < k; ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d e = poly[(i + 1) % k] - a;
    const double L2 = e.squaredNorm();
    const double t = L2 > 0 ? std::clamp(e.dot(p - a) / L2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * e - p).norm());
  }
  return best;
}

}  // namespace

ConvexHull ComputeConvexHull(std::span<const Eigen::Vector3d> points, std::string_view field) {
  const std::string f(field);
  TVCBF_THROW_UNLESS(points.size() >= 4, f, "must have at least 4 points, got " + std::to_string(points.size()));
  std::vector<coordT> coords;
  coords.reserve(3 * points.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) ThrowInputError(f + "[" + std::to_string(i) + "]", "must be finite, got " + FormatVector(points[i]));
    coords.insert(coords.end(), {points[i].x(), points[i].y(), points[i].z()});
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  const double extent = (hi - lo).maxCoeff();
  TVCBF_THROW_UNLESS(extent > 0 && std::isfinite(extent), f,
                     "must span 3 dimensions, got every point at " + FormatVector(points[0]));

  ConvexHull hull;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  MemoryStream err;
  qh_zero(qh, err.file());
  char flags[] = "qhull";
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, flags, nullptr, err.file());
  std::string why;
  if (code == 0) {
    std::unordered_map<unsigned, int> index;
    vertexT* vertex;
    vertexT** vertexp;
    FORALLvertices {
      index[vertex->id] = static_cast<int>(hull.vertices.size());
      hull.vertices.emplace_back(vertex->point[0], vertex->point[1], vertex->point[2]);
    }
    facetT* facet;
    FORALLfacets {
      const Eigen::Vector3d n = Eigen::Vector3d(facet->normal[0], facet->normal[1], facet->normal[2]).normalized();
      double offset = -std::numeric_limits<double>::infinity();
      for (const auto& p : points) offset = std::max(offset, n.dot(p));
      std::vector<int> ids;
      setT* ordered = qh_facet3vertex(qh, facet);
      FOREACHvertex_(ordered) ids.push_back(index.at(vertex->id));
      qh_settempfree(qh, &ordered);
      hull.normals.push_back(n);
      hull.offsets.push_back(offset);
      hull.facets.push_back(std::move(ids));
    }
  } else {
    why = err.FirstLine();
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0) {
    ThrowInputError(f, "must span 3 dimensions (a closed, non-flat set of " + std::to_string(points.size()) +
                           " points); qhull: " + (why.empty() ? "error " + std::to_string(code) : why));
  }

  // Volume and centroid: tetrahedra from an interior point to fans of the facets.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : hull.vertices) ref += v;
  ref /= static_cast<double>(hull.vertices.size());
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double volume = 0;
  for (const auto& ids : hull.facets) {
    for (size_t i = 1; i + 1 < ids.size(); ++i) {
      const Eigen::Vector3d& a = hull.vertices[ids[0]];
      const Eigen::Vector3d& b = hull.vertices[ids[i]];
      const Eigen::Vector3d& c = hull.vertices[ids[i + 1]];
      const double vol = std::abs((a - ref).dot((b - ref).cross(c - ref))) / 6.0;
      volume += vol;
      moment += vol * (ref + a + b + c) / 4.0;
    }
  }
  TVCBF_THROW_UNLESS(volume > 1e-12 * extent * extent * extent, f,
                     "must span 3 dimensions, got a hull of volume " + FormatNumber(volume) + " (flat points)");
  hull.volume = volume;
  hull.centroid = moment / volume;
  return hull;
}

double DistanceToHull(const ConvexHull& hull, const Eigen::Vector3d& p) {
  bool inside = true;
  for (int i = 0; i < hull.num_facets() && inside; ++i) inside = hull.normals[i].dot(p) <= hull.offsets[i];
  if (inside) return 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> poly;
  for (int i = 0; i < hull.num_facets(); ++i) {
    poly.clear();
    for (int id : hull.facets[i]) poly.push_back(hull.vertices[id]);
    best = std::min(best, DistanceToPolygon(poly, hull.normals[i], p));
  }
  return best;
}

HullPolytope PolytopeFromHull(const ConvexHull& hull, int max_faces) {
  TVCBF_THROW_UNLESS(max_faces >= kMinHullMaxFaces && max_faces <= kMaxHalfspaces, "hull_max_faces",
                     "must be between " + std::to_string(kMinHullMaxFaces) + " and " + std::to_string(kMaxHalfspaces) +
                         ", got " + std::to_string(max_faces));
  TVCBF_THROW_UNLESS(hull.num_facets() >= 4 && hull.volume > 0, "hull", "must be a 3-D hull with at least 4 facets, got " +
                                                                         std::to_string(hull.num_facets()));
  HullPolytope out;
  out.p_MC = hull.centroid;
  out.hull_facets = hull.num_facets();
  const Eigen::Vector3d& c = hull.centroid;
  // Planes in the centroid frame: n . x <= b.
  std::vector<Eigen::Vector3d> n;
  std::vector<double> b;
  if (hull.num_facets() <= max_faces) {
    for (int i = 0; i < hull.num_facets(); ++i) {
      n.push_back(hull.normals[i]);
      b.push_back(hull.offsets[i] - hull.normals[i].dot(c));
    }
  } else {
    out.approximated = true;
    double scale = 0;
    for (const auto& v : hull.vertices) scale = std::max(scale, (v - c).norm());
    // Start: the bounding box (supporting planes along +-x, +-y, +-z).
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[axis] = sign;
        double s = -std::numeric_limits<double>::infinity();
        for (const auto& v : hull.vertices) s = std::max(s, e.dot(v - c));
        n.push_back(e);
        b.push_back(s);
      }
    }
    std::vector<Eigen::Vector3d> V;
    for (int k = 0; k < 8; ++k) V.emplace_back(k & 1 ? b[0] : -b[1], k & 2 ? b[2] : -b[3], k & 4 ? b[4] : -b[5]);
    std::vector<double> hb(hull.num_facets());
    for (int f = 0; f < hull.num_facets(); ++f) hb[f] = hull.offsets[f] - hull.normals[f].dot(c);
    const double tol = 1e-12 * scale;
    while (static_cast<int>(n.size()) < max_faces) {
      // The approximation vertex farthest outside a hull facet plane, and that plane.
      double worst = tol;
      int cut = -1;
      for (const auto& v : V) {
        for (int f = 0; f < hull.num_facets(); ++f) {
          const double e = hull.normals[f].dot(v) - hb[f];
          if (e > worst) {
            worst = e;
            cut = f;
          }
        }
      }
      if (cut < 0) break;  // every vertex is on the hull: the approximation is exact
      const Eigen::Vector3d& nc = hull.normals[cut];
      const double bc = hb[cut];
      std::vector<Eigen::Vector3d> W;
      for (const auto& v : V) {
        if (nc.dot(v) <= bc + tol) W.push_back(v);
      }
      const int m = static_cast<int>(n.size());
      for (int i = 0; i < m; ++i) {
        for (int j = i + 1; j < m; ++j) {
          Eigen::Matrix3d M;
          M << nc.transpose(), n[i].transpose(), n[j].transpose();
          if (std::abs(M.determinant()) < 1e-12) continue;
          const Eigen::Vector3d v = M.partialPivLu().solve(Eigen::Vector3d(bc, b[i], b[j]));
          bool ok = true;
          for (int l = 0; l < m && ok; ++l) ok = n[l].dot(v) <= b[l] + 1e-9 * scale;
          if (!ok) continue;
          bool dup = false;
          for (const auto& w : W) dup = dup || (w - v).norm() < 1e-9 * scale;
          if (!dup) W.push_back(v);
        }
      }
      n.push_back(nc);
      b.push_back(bc);
      V = std::move(W);
    }
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n.size()), 3);
  Eigen::VectorXd bv(static_cast<Eigen::Index>(n.size()));
  for (size_t i = 0; i < n.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) = n[i].transpose();
    bv[static_cast<Eigen::Index>(i)] = b[i];
  }
  out.shape = Shape::Polytope(A, bv);
  if (out.approximated) {
    for (const auto& v : out.shape.vertices()) out.hausdorff = std::max(out.hausdorff, DistanceToHull(hull, v + c));
  }
  return out;
}

HullPolytope HullPolytopeOf(std::span<const Eigen::Vector3d> points, int max_faces, std::string_view field) {
  return PolytopeFromHull(ComputeConvexHull(points, field), max_faces);
}

}  // namespace tvcbf
