/* STM32F407xG (RM0090 section 2.3, datasheet DS8626 memory map): 1 MiB flash at 0x08000000
 * (aliased at 0 when booting from flash), 112 KiB SRAM1 + 16 KiB SRAM2 contiguous at 0x20000000.
 * The 64 KiB CCM RAM at 0x10000000 is not used (no DMA access; nothing here needs it). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 896K
  KEYSLOT (r) : ORIGIN = 0x080E0000, LENGTH = 128K  /* sector 11: erased and written on its own */
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
HLAD_STACK_SIZE = 4K;  /* the budget checked by make size (tools/stack_usage.py) */
INCLUDE sections.ld
