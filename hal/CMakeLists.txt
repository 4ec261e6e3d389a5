# Linux I/O: the CAN bus (SocketCAN and an in-process VirtualCanBus with fault injection).
amr_add_module(hal DEPS amr_core)
