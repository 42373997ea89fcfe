mocap:
  extra_trackers: [{}]
