// The PCL 1.13 baseline of `apple bench detect`: Algorithm 1 as the paper's authors built it, from
// PCL components with apple's parameters. PCL stays inside this file.
//
//   transformPointCloud -> removeNaNFromPointCloud
//   -> SACSegmentation (SACMODEL_PERPENDICULAR_PLANE about z, eps angle alpha, RANSAC), with the
//      same retry loop: a plane not at h_pallet +- e_pallet has its inliers removed (ExtractIndices)
//   -> box: the inliers' axis-aligned extent in the plane frame (cheaper than apple's min-area
//      rectangle, so this favours PCL)
//   -> crop by height above the plane and the box
//   -> EuclideanClusterExtraction with a KdTree (same tolerance and cluster sizes)
//   -> per cluster computeMeanAndCovarianceMatrix + eigen-decomposition.

#include <benchmark/benchmark.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/common/centroid.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/filter.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>

#include <cmath>

#include "apple/perception/detector.hpp"
#include "apple/perception/synthetic.hpp"
#include "bench_report.hpp"

namespace apple::bench {
namespace {

using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;

std::size_t detect_with_pcl(const CloudXYZ& camera_cloud, const Eigen::Isometry3d& T_world_camera,
                            const perception::DetectorConfig& config) {
  CloudXYZ::Ptr world(new CloudXYZ);
  pcl::transformPointCloud(camera_cloud, *world, T_world_camera.matrix().cast<float>());
  CloudXYZ::Ptr dense(new CloudXYZ);
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(*world, *dense, kept);

  CloudXYZ::Ptr remaining(new CloudXYZ(*dense));
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(config.alpha);
  seg.setDistanceThreshold(config.plane_threshold);
  seg.setMaxIterations(config.ransac_iterations);
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  bool found = false;
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  for (int attempt = 0; attempt < config.max_plane_attempts; ++attempt) {
    if (static_cast<double>(remaining->size()) < config.min_remaining_fraction * static_cast<double>(dense->size())) break;
    seg.setInputCloud(remaining);
    seg.segment(*inliers, coefficients);
    if (inliers->indices.empty()) break;
    n = Eigen::Vector3d(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
    d = -coefficients.values[3];
    if (n.z() < 0.0) {
      n = -n;
      d = -d;
    }
    if (std::abs(d / n.z() - config.h_pallet) <= config.e_pallet &&
        inliers->indices.size() >= config.min_plane_inliers) {
      found = true;
      break;
    }
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    extract.setInputCloud(remaining);
    extract.setIndices(inliers);
    extract.setNegative(true);
    CloudXYZ::Ptr rest(new CloudXYZ);
    extract.filter(*rest);
    remaining = rest;
  }
  if (!found) return 0;

  // Box of the inliers in the plane frame.
  Eigen::Vector3d ex = (Eigen::Vector3d::UnitX() - n * n.x()).normalized();
  const Eigen::Vector3d ey = n.cross(ex);
  double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9;
  for (const auto i : inliers->indices) {
    const Eigen::Vector3d p = (*remaining)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>();
    u_min = std::min(u_min, ex.dot(p));
    u_max = std::max(u_max, ex.dot(p));
    v_min = std::min(v_min, ey.dot(p));
    v_max = std::max(v_max, ey.dot(p));
  }
  pcl::PointIndices::Ptr crop(new pcl::PointIndices);
  for (std::size_t i = 0; i < dense->size(); ++i) {
    const Eigen::Vector3d p = (*dense)[i].getVector3fMap().cast<double>();
    const double h = n.dot(p) - d;
    const double u = ex.dot(p), v = ey.dot(p);
    if (h > config.crop_min_height && h < config.d_eps && u >= u_min - config.box_margin &&
        u <= u_max + config.box_margin && v >= v_min - config.box_margin && v <= v_max + config.box_margin) {
      crop->indices.push_back(static_cast<int>(i));
    }
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(dense, std::make_shared<const pcl::Indices>(crop->indices));
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(config.cluster.tolerance);
  ec.setMinClusterSize(static_cast<pcl::uindex_t>(config.cluster.min_points));
  ec.setMaxClusterSize(static_cast<pcl::uindex_t>(config.cluster.max_points));
  ec.setSearchMethod(tree);
  ec.setInputCloud(dense);
  ec.setIndices(crop);
  ec.extract(clusters);

  std::size_t upright = 0;
  for (const auto& cluster : clusters) {
    Eigen::Matrix3f covariance;
    Eigen::Vector4f centroid;
    pcl::computeMeanAndCovarianceMatrix(*dense, cluster, covariance, centroid);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(covariance);
    const float c = std::abs(eig.eigenvectors().col(2).cast<double>().dot(n)) > std::cos(config.alpha_axis) ? 1.0f : 0.0f;
    upright += c > 0.0f ? 1 : 0;
  }
  return clusters.size() + upright;
}

}  // namespace

void add_detect_pcl_cases(const perception::Scene& scene, const perception::DetectorConfig& config) {
  CloudXYZ cloud(scene.cloud.width, scene.cloud.height);
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    cloud[i] = pcl::PointXYZ(scene.cloud.x[i], scene.cloud.y[i], scene.cloud.z[i]);
  }
  cloud.is_dense = false;
  add_case("frame_640x480", "pcl", [cloud, T = scene.T_world_camera, config](benchmark::State& state) {
    std::size_t found = 0;
    for (auto _ : state) {
      found += detect_with_pcl(cloud, T, config);
      benchmark::DoNotOptimize(found);
    }
  });
}

}  // namespace apple::bench
