# Global planner (lane- and region-aware A*), DWA local planner, region-entry behaviour and
# recovery. Takes costs as core grids (the costmap's published master), knows nothing of DDS.
amr_add_module(planning DEPS amr_core amr_config)
