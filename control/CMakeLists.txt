# The fixed-rate control loop: kinematics, limits, odometry, safety supervision, timing.
amr_add_module(control DEPS amr_hal amr_config amr_core)
