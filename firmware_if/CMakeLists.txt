# The wheel-module wire protocol (CiA 301 / 402 codecs), the master-side WheelModuleDriver and,
# under emulator/, the module's firmware simulated (object dictionary, 402 states, motor).
amr_add_module(firmware_if DEPS amr_hal amr_config)
