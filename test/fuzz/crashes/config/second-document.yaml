control: {rate_hz: 50}
---
geofence: {enabled: false}
