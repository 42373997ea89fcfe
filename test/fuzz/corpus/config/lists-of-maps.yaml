mocap:
  tracker: drone1@127.0.0.1:3883
  extra_trackers: [{name: target, sensor: 0}, {name: b, sensor: 2}, c]
mission:
  type: waypoints
  waypoints: {points: [[0, 0, 1], [1, 0, 1, 0.5]], speed_mps: 0.3}
sim:
  vrpn:
    trackers:
      - {name: drone1, sensors: 1}
      - {name: target, sensors: 2}
      - solo
  target: {enabled: true, tracker: target, blackout: {at_s: 1, duration_s: 2}}
