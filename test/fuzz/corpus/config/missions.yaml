missions:
  up:
    type: hover
  follow:
    type: follow
supervisor:
  takeoff_timeout_ms: 8000
