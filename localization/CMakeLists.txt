# AMCL: adaptive Monte Carlo localization on a 2D lidar and a static occupancy grid.
# Pure core: takes core types (Grid, Pose2) and its config section; no costmap, no DDS.
amr_add_module(localization DEPS amr_core amr_config PUBLIC_LIBS Eigen3::Eigen)
