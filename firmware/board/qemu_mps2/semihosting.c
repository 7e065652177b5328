/*
 * board/qemu_mps2/semihosting.c - see semihosting.h.
 */
#include "semihosting.h"

#include <string.h>

enum {
    SYS_OPEN = 0x01,
    SYS_CLOSE = 0x02,
    SYS_WRITE0 = 0x04,
    SYS_READ = 0x06,
    SYS_SEEK = 0x0A,
    SYS_GET_CMDLINE = 0x15,
    SYS_EXIT = 0x18
};

/* SYS_OPEN mode 1 is fopen()'s "rb". */
#define OPEN_MODE_READ_BINARY 1u
/* SYS_EXIT reasons (ADP_Stopped_*): QEMU exits 0 for ApplicationExit and 1
   for any other reason. */
#define STOPPED_APPLICATION_EXIT 0x20026u
#define STOPPED_RUN_TIME_ERROR 0x20023u

static int32_t semihosting_call(uint32_t operation, const void *parameter)
{
    register uint32_t r0 __asm__("r0") = operation;
    register const void *r1 __asm__("r1") = parameter;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

int32_t semihosting_open_read(const char *path)
{
    const uint32_t block[3] = {(uint32_t)path, OPEN_MODE_READ_BINARY, (uint32_t)strlen(path)};
    return semihosting_call(SYS_OPEN, block);
}

int32_t semihosting_read(int32_t handle, void *buffer, uint32_t length)
{
    const uint32_t block[3] = {(uint32_t)handle, (uint32_t)buffer, length};
    /* SYS_READ returns the number of bytes NOT read. */
    const int32_t not_read = semihosting_call(SYS_READ, block);
    if (not_read < 0 || (uint32_t)not_read > length) {
        return -1;
    }
    return (int32_t)(length - (uint32_t)not_read);
}

int32_t semihosting_seek(int32_t handle, uint32_t position)
{
    const uint32_t block[2] = {(uint32_t)handle, position};
    return semihosting_call(SYS_SEEK, block);
}

void semihosting_close(int32_t handle)
{
    const uint32_t block[1] = {(uint32_t)handle};
    (void)semihosting_call(SYS_CLOSE, block);
}

void semihosting_write_string(const char *text)
{
    (void)semihosting_call(SYS_WRITE0, text);
}

int32_t semihosting_command_line(char *buffer, uint32_t size)
{
    uint32_t block[2] = {(uint32_t)buffer, size};
    if (size == 0u || semihosting_call(SYS_GET_CMDLINE, block) != 0) {
        return -1;
    }
    buffer[block[1] < size ? block[1] : size - 1u] = '\0';
    return 0;
}

void semihosting_exit(int success)
{
    /* On AArch32 the reason is passed in r1 itself, not in a block. */
    (void)semihosting_call(SYS_EXIT,
                           (const void *)(success ? STOPPED_APPLICATION_EXIT : STOPPED_RUN_TIME_ERROR));
    for (;;) {
    }
}
