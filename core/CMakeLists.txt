# Value types and math. No I/O, no third-party dependency but the standard library.
amr_add_module(core PUBLIC_LIBS Threads::Threads)
