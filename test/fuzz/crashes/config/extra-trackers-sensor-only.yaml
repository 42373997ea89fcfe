mocap:
  extra_trackers: [{sensor: 1}]
