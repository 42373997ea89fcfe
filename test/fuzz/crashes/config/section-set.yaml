#set geofense.max_m=[0.5,0.5,0.5]
