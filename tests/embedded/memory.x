/* A generic Cortex-M4F: 512 KiB flash, 128 KiB RAM (e.g. STM32F4-class). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
