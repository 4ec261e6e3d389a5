# Linux I/O: CAN buses, lidar source, real-time thread set-up.
amr_add_module(hal DEPS amr_core PUBLIC_LIBS Threads::Threads)
