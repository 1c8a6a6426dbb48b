/*
 * Memory of the Cortex-M7 example: QEMU's mps2-an500 (Arm MPS2, AN500 FPGA image), code
 * and constants in ZBT SSRAM1 at 0 (as flash), data in SSRAM2/3 at 0x20000000 limited to
 * 512 kB, the size of the SRAM of a typical Cortex-M7 part (STM32F7, i.MX RT10xx have
 * 320 kB - 1 MB). The link fails if the program does not fit, so a successful build
 * proves the footprint. For another board change ORIGIN and LENGTH.
 */
MEMORY
{
	FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1M
	RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
}

STACK_SIZE = 32K;

ENTRY(m7_reset)

SECTIONS
{
	.text : {
		KEEP(*(.vectors))
		*(.text .text.*)
		*(.rodata .rodata.*)
		. = ALIGN(4);
	} > FLASH

	.ARM.exidx : {
		*(.ARM.exidx* .gnu.linkonce.armexidx.*)
	} > FLASH

	_sidata = LOADADDR(.data);
	.data : {
		. = ALIGN(4);
		_sdata = .;
		*(.data .data.*)
		. = ALIGN(4);
		_edata = .;
	} > RAM AT > FLASH

	.bss (NOLOAD) : {
		. = ALIGN(8);
		_sbss = .;
		*(.bss .bss.*)
		*(COMMON)
		. = ALIGN(8);
		_ebss = .;
	} > RAM

	.stack (NOLOAD) : {
		. = ALIGN(8);
		_sstack = .;
		. = . + STACK_SIZE;
		_estack = .;
	} > RAM
}
