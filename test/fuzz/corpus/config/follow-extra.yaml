mocap:
  extra_trackers:
    - {name: target, sensor: 0}
missions:
  chase:
    type: follow
    follow: {tracker: target}
  path:
    type: waypoints
    waypoints:
      points:
        - [0, 0, 1.5]
        - [0.5, 0.5, 1.5]
