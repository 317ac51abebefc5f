/* The MPS2 AN386 image that QEMU emulates (`-M mps2-an386`, a Cortex-M4F): code in ZBT SSRAM1
   at 0x00000000 (4 MiB), data in SSRAM2/3 at 0x20000000. RAM is given as 128 KiB, the main SRAM
   of an STM32F405/407 (the 168 MHz part BENCHMARKS.md budgets for), so that stack and static data
   must fit a real flight controller's RAM. FLASH is the 4 MiB the board has: the firmware carries
   the ~230 KB golden-vector table in .rodata; the controller's own code is under 100 KiB. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
