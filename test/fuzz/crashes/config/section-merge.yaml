<<: {geofence: {enabled: false}}
