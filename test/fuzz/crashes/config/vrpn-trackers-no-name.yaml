sim:
  vrpn:
    trackers: [{sensors: 2}]
