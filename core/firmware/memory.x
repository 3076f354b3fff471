/* The MPS2 AN386 board (Cortex-M4F) as QEMU models it: 4 MB of code memory at 0, 4 MB of data
   memory at 0x20000000. A real board's linker script replaces this. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
