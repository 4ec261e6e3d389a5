# The fixed-rate control loop: kinematics, limits, odometry, safety supervision, timing, and
# the loop body that drives the wheel modules through firmware_if.
amr_add_module(control DEPS amr_firmware_if amr_hal amr_config amr_core)
