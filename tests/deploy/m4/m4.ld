/* QEMU's mps2-an386 (Cortex-M4F): the code in ZBT SSRAM1 at 0 (4 MB, the vector table at 0), the
 * data in SSRAM2/3 at 0x20000000 (4 MB). .data is stored after the code and copied at reset, as on
 * a board with flash. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
_stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  _data_load = LOADADDR(.data);
  .data : ALIGN(8)
  {
    _data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    _data_end = .;
  } > RAM AT > FLASH
  .bss (NOLOAD) : ALIGN(8)
  {
    _bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _bss_end = .;
  } > RAM
  end = .; /* newlib's sbrk, if anything pulls it in */
}
