#set control.nmpc.steps=20
#set mission.type=hover
#set daemon.autostart=true
mission:
  type: square
