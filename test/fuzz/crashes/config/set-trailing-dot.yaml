#set control.rate_hz.=1
