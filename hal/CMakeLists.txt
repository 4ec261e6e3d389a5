# Linux I/O: the CAN bus (SocketCAN and an in-process VirtualCanBus with fault injection),
# real-time thread set-up.
amr_add_module(hal DEPS amr_core PUBLIC_LIBS Threads::Threads)
