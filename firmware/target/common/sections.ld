/* Section layout shared by the ECU images. The board script defines MEMORY (FLASH, RAM) and
 * HLAD_STACK_SIZE, then INCLUDEs this file. RAM order: stack first (lowest addresses, so an
 * overflow faults below the RAM instead of corrupting .data), then .data, then .bss. */
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector ORIGIN(FLASH) :
  {
    __isr_vector_start__ = .;
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: -fno-exceptions leaves only libgcc's, kept so the link does not fail. */
  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_start__ = .;
    . = . + HLAD_STACK_SIZE;
    . = ALIGN(8);
    __stack_end__ = .;
  } > RAM

  .data :
  {
    . = ALIGN(4);
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* The key slot (firmware/secoc/key_slot.hpp): 32 bytes at the start of its own flash sector,
   * written at provisioning (tools/keyslot.py), read once at start. */
  .hlad_key_slot ORIGIN(KEYSLOT) :
  {
    KEEP(*(.hlad_key_slot))
  } > KEYSLOT

  /* Nothing may need these: their presence would mean C++ exception or destructor machinery. */
  /DISCARD/ :
  {
    *(.fini_array*)
    *(.init)
    *(.fini)
  }

  .ARM.attributes 0 : { *(.ARM.attributes) }
}

ASSERT(__stack_end__ - __stack_start__ >= HLAD_STACK_SIZE, "stack region too small")
ASSERT(SIZEOF(.hlad_key_slot) == 32, "the image defines exactly one 32-byte key slot")
