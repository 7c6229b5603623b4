#include "benchmarks.hpp"

namespace apple::bench {

void add_kinematics_cases();
void add_detect_cases();
void add_hqp_cases();
void add_sim_cases();
void add_nav_cases();
Report measure_mission(const RunOptions& options);
Report measure_localize(const RunOptions& options);
Report measure_plan(const RunOptions& options);
Report measure_smooth(const RunOptions& options);

std::vector<BenchmarkEntry> benchmark_table() {
  return {
      {"kinematics", "iiwa 14 link poses + tool Jacobian: apple vs orocos-kdl", &add_kinematics_cases, nullptr},
      {"detect", "Algorithm 1 on a 640x480 depth frame: apple vs PCL 1.13", &add_detect_cases, nullptr},
      {"hqp", "hierarchical QP on arm, generated (n = 8..30) and MPC stacks, cold and warm: apple vs qpmad and LexLS (when built)", &add_hqp_cases, nullptr},
      {"sim", "default scenario: physics real-time factor, palm depth frame (render vs mj_ray), lidar scan (ray caster vs mj_ray, also in a 1,987-geom warehouse)", &add_sim_cases, nullptr},
      {"nav", "NDT occupancy map: one 32 x 360 lidar scan inserted with ray clearing (0.4 m cells), the NDT of one scan, its D2D registration, one NDT-MCL update with 500 particles (dual timescale and static map); likelihood-field MCL: the 0.05 m field of a 60 x 40 m hall, a slice, one update of 500 particles x 60 beams", &add_nav_cases, nullptr},
      {"mission", "the pick-and-place skill's control tick per phase on the default scenario, planning off the tick", nullptr,
       &measure_mission},
      {"localize", "one recorded drive through the changed warehouse, replayed by dual-timescale NDT-MCL, NDT-MCL in the static map, the "
                   "likelihood-field MCL baseline and PCL's NDT scan-to-map tracking (when built with PCL): update times, and the errors "
                   "against the truth as metrics",
       nullptr, &measure_localize},
      {"plan", "lattice ARA* on 10 cross-hall queries of a generated 50 x 30 m warehouse: time to the first path, share solved and "
               "path length at a 1 s budget, against OMPL 1.5's BIT*, Informed RRT* and RRT* in a Reeds-Shepp space (when built with OMPL)",
       nullptr, &measure_plan},
      {"smooth", "the path smoother on 30 cross-hall lattice paths of the same warehouse (about 30 m): apple's interior-point solver "
                 "against Ipopt 3.11 with MUMPS on the same problems, time per path with the share smoothed and iterations",
       nullptr, &measure_smooth},
  };
}

}  // namespace apple::bench
