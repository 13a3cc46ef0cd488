/* QEMU mps2-an386 (hw/arm/mps2.c): ZBT SSRAM1, 4 MiB at 0x00000000, holds the vector table
 * and code (QEMU loads the ELF there, VTOR resets to 0); ZBT SSRAM2&3, 4 MiB at 0x20000000,
 * is the data RAM. Both are RAM in QEMU; the image uses only what an STM32F407 would have, so
 * the sizes below mirror the production image's regions. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 896K
  KEYSLOT (r) : ORIGIN = 0x000E0000, LENGTH = 128K  /* where the STM32 has its sector 11 */
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
HLAD_STACK_SIZE = 4K;
INCLUDE sections.ld
