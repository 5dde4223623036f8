// Point clouds (PCD ascii/binary/binary_compressed, PLY) through PCL, with
// the thesis's preprocessing, then voxel occupancy at the leaf size with
// cells assigned in double (spec section 1; PCL's own voxel filters work in
// float and never decide a cell here). Only io/cloud/cloud.cpp includes PCL.
//
// Per view, in order: load; drop NaN/infinite points; keep points whose
// distance from the sensor origin (after units and scale, before the
// transform) lies in [range_min, range_max]; apply the transform; keep points
// inside the box of interest (roi); statistical outlier removal (k nearest
// neighbours, drop points whose mean neighbour distance exceeds mean +
// alpha * stddev; k = 0 disables). Views after the first are then aligned to
// the first by ICP when `register_icp`, else taken to share its frame; the
// union is voxelised: a voxel is occupied when a kept point falls in it.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/io/reader_options.hpp"

namespace graspmap::io {

struct CloudOptions {
  GeometryOptions geo;
  double range_min = 0, range_max = INFINITY;  // range=MIN,MAX (metres from the sensor)
  bool has_roi = false;
  double roi[6] = {0, 0, 0, 0, 0, 0};          // roi=XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX (metres, after transform)
  int sor_k = 30;                              // sor_k=N (0: no outlier removal)
  double sor_alpha = 1.0;                      // sor_alpha=A
  bool register_icp = false;                   // register=icp|none
  double icp_max_distance = NAN;               // icp_distance=METRES (default 5 leaves)
  int icp_iterations = 50;                     // icp_iterations=N
};

// Consumes the cloud keys (and the geometry keys); false for any other key.
bool take_cloud_option(CloudOptions& o, const std::string& key, const std::string& value);

struct CloudViewStats {
  std::string path;
  uint64_t points = 0;      // in the file
  uint64_t finite = 0;      // after NaN removal
  uint64_t in_range = 0;    // after the range crop
  uint64_t in_roi = 0;      // after the box of interest
  uint64_t kept = 0;        // after outlier removal
  uint64_t dropped_outliers = 0;
  bool registered = false;
  double icp_fitness = NAN;  // mean squared correspondence distance (m^2)
  bool icp_converged = false;
};

struct CloudResult {
  std::vector<Vec3> points;  // kept points of every view, metres, double
  std::vector<CloudViewStats> views;
};

// Throws std::runtime_error with one line naming the file: unreadable or
// unsupported, no x/y/z fields, no finite point, nothing left after cropping.
CloudResult load_clouds(const std::vector<std::string>& paths, const CloudOptions& opt);

// Occupied voxels of the points at leaf h, as maximal x runs in spec voxel
// order; returns the number of voxels.
uint64_t voxelize_points(const std::vector<Vec3>& points, double h,
                         const std::function<void(const Index3& min, uint32_t length)>& run);

// Splits a multi-view source "a.pcd;b.pcd" on ';'.
std::vector<std::string> split_sources(const std::string& source);

}  // namespace graspmap::io
