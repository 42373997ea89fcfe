#set control.nmpc=&x {b: *x}
