# amr-traffic-server configuration. Paths are relative to this file; an empty path is not
# published. Units: m, s, Hz.
comm:
  domain_id: 0
  transport: local              # local (shared memory + 127.0.0.1) | network
  interfaces: []                # for network: IPv4 addresses of the site interfaces
  discovery_server: ""          # "IPv4:port" of a Fast DDS discovery server, or empty
  secure: false                 # DDS Security (docs/security.md): authentication, access control
  keystore: ""                  # with secure: `amr keystore init` directory (absolute, or from cwd)
  ros2:                         # the ROS 2 face (docs/ros2.md); on for the server and every robot together
    enabled: false              # on: /map as nav_msgs/OccupancyGrid (ours moves to /amr/map), masks, regions
    namespace: ""               # "" = the root: /map, /keepout_filter_mask, /traffic/regions
    map_frame: map
map: ""                         # map_server YAML of the static map
prohibition_mask: ""            # map_server YAML (8-bit image)
lane_mask: ""                   # YAML naming a 16-bit PNG (hundredths of a degree)
regions: ""                     # region list: - {id, polygon: [[x, y], ...], margin, wait_points}
robot_radius_m: 0.3             # default region margin = radius + 0.2
robots: []                      # pose topics /<robot>/pose watched from the start
journal: ""                     # arbiter journal (grants survive a restart); empty = none
relay_rate_hz: 10.0             # /multi_robot heartbeat: whole fleet at least this often
relay_on_pose: true             # relay each new pose at once (event-driven)
relay_max_rate_hz: 0.0          # cap on the event-driven relay (big fleets); 0 = none
relay_radius_m: 0.0             # > 0: each robot gets only robots this near (/<robot>/fleet); 0 = off
region_state_max_rate_hz: 0.0   # cap on /region_state (big fleets); 0 = every change at once
ticket_reply_per_robot: false   # true: each reply on /<robot>/ticket_reply of its robot only
control_socket: ""              # for `amr ctl`; empty = $XDG_RUNTIME_DIR or /tmp default
nice: 0                         # CPU priority as nice(1), -20..19; < 0 needs root or CAP_SYS_NICE
arbiter:
  ageing_per_s: 0.1             # priority gained per second of waiting (no starvation)
  contention_window_s: 0.0      # requests this close together are decided by priority
  restart_grace_s: 3.0          # after a start grant nothing until the robots reported (docs/traffic.md)
  max_waited_s: 600.0           # cap on a re-sent request's claimed wait (rebuilds queue order)
