/* The native board's CPU: the firmware's main() on a stack of its own, interrupted at
 * basic blocks (docs/native-board.md, "Execution model").
 *
 * gcc's -fsanitize-coverage=trace-pc puts a call to __sanitizer_cov_trace_pc at the
 * start of every basic block of the firmware; that call is the one place where the
 * board takes interrupts and where main() stops (parks) to give the host its turn.
 * -fsanitize=thread with --param tsan-distinguish-volatile=1 puts a call before every
 * volatile access; those on the register file are how the peripherals see the
 * firmware's reads and writes (a write is acted on at the next call, once it is done).
 *
 * Everything here runs on one host thread: the host calls in (hil_rx, hil_advance,
 * hil_main_pass ...), the CPU context runs until it parks, control comes back.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/time.h>
#include <setjmp.h>
#include <ucontext.h>
#include <unistd.h>

#include "hil_native.h"

__attribute__((aligned(16))) volatile unsigned char __hil_sfr[HIL_SFR_BYTES];

/* The firmware's entry point and its interrupt vectors (the build appends a record
 * to the "hil_vectors" section of each translation unit for each ISR it declares). */
extern void main(void);
struct hil_vector { unsigned short number; void (*isr)(void); const char *name; };
extern const struct hil_vector *const __start_hil_vectors[] __attribute__((weak, visibility("hidden")));
extern const struct hil_vector *const __stop_hil_vectors[] __attribute__((weak, visibility("hidden")));
/* The firmware's statics, laid together by the build's linker script. */
extern char __hil_fw_start[] __attribute__((weak, visibility("hidden")));
extern char __hil_fw_end[] __attribute__((weak, visibility("hidden")));

enum { STOP_NONE, STOP_IDLE, STOP_BUDGET, STOP_LPM, STOP_HUNG, STOP_RETURNED };
#define SR_GIE 0x0008u
#define SR_CPUOFF 0x0010u
#define N_VECTORS 32
#define MAX_DEPTH 16
#define STACK_BYTES (1u << 20)
#define IDLE_STATE_BYTES (64u << 10)

void __sanitizer_cov_trace_pc(void);

/* Callee-saved registers at the last block hook (written by the hook's entry). */
HIL_HIDDEN uint64_t hil_cs[6];

static struct {
    uint16_t sr;
    int depth;                      /* ISR nesting: 0 = main */
    uint16_t frame_sr[MAX_DEPTH];   /* the SR each ISR will restore on RETI */
    int frame_vector[MAX_DEPTH];
    int stop, started, hung;
    int in_cpu;                     /* firmware code is running (main's context or an ISR on the host's stack) */
    int on_host;                    /* the running ISRs were taken while main was parked: on the host's stack */
    jmp_buf escape;                 /* how a hung ISR on the host's stack leaves */
    volatile sig_atomic_t spin;     /* on_spin found the CPU in an empty endless loop */
    uintptr_t last_pc;              /* the firmware's last block, for a crash report */
    ucontext_t host, cpu;
    char *stack;                    /* STACK_BYTES, a guard page below */
    void (*isr[N_VECTORS])(void);
    const char *isr_name[N_VECTORS];
    uint64_t budget_main, budget_isr, max_isr_runs;
    uint64_t main_blocks;           /* this barrier's */
    uint64_t isr_blocks[MAX_DEPTH];
    uint64_t blocks_total;
    uint64_t aclk_ticks;
    char *pristine;                 /* the statics as loaded */
} cpu;

/* Timing proxy: blocks per ISR run (per vector) and per main pass. */
#define HIST 4096
static struct proxy { uint64_t runs, total, worst; uint32_t hist[HIST + 1]; } proxy_isr[N_VECTORS], proxy_main;

static void proxy_add(struct proxy *p, uint64_t blocks)
{
    p->runs++;
    p->total += blocks;
    if (blocks > p->worst) p->worst = blocks;
    p->hist[blocks < HIST ? blocks : HIST]++;
}

/* Idle detection: main is idle when it is at the same block with the same registers,
 * stack and statics as at a checkpoint, with no register effect in between (Brent's
 * cycle finding: checkpoints at 1, 2, 4, ... blocks). */
static struct {
    int valid;
    uintptr_t pc, sp;
    uint64_t cs[6], io;
    uint16_t sr;
    uint64_t power, lam;
    size_t stack_len;
    char state[IDLE_STATE_BYTES];
} idle;

static size_t fw_bytes(void) { return __hil_fw_start ? (size_t)(__hil_fw_end - __hil_fw_start) : 0; }

static int idle_matches(uintptr_t pc, uintptr_t sp, const uint64_t cs[6])
{
    size_t fw = fw_bytes(), stack_len = (size_t)((uintptr_t)(cpu.stack + STACK_BYTES) - sp);
    if (!idle.valid || idle.pc != pc || idle.sp != sp || idle.io != hil_io_count || idle.sr != cpu.sr
        || memcmp(idle.cs, cs, sizeof idle.cs) != 0 || idle.stack_len != stack_len)
        return 0;
    if (memcmp(idle.state, __hil_fw_start, fw) != 0) return 0;
    return memcmp(idle.state + fw, (const void *)sp, stack_len) == 0;
}

static void idle_checkpoint(uintptr_t pc, uintptr_t sp, const uint64_t cs[6])
{
    size_t fw = fw_bytes(), stack_len = (size_t)((uintptr_t)(cpu.stack + STACK_BYTES) - sp);
    if (fw + stack_len > IDLE_STATE_BYTES) { idle.valid = 0; return; }   /* too big to compare: budget only */
    idle.valid = 1;
    idle.pc = pc; idle.sp = sp; idle.io = hil_io_count; idle.sr = cpu.sr; idle.stack_len = stack_len;
    memcpy(idle.cs, cs, sizeof idle.cs);
    memcpy(idle.state, __hil_fw_start, fw);
    memcpy(idle.state + fw, (const void *)sp, stack_len);
}

static void idle_reset(void) { idle.valid = 0; idle.power = 1; idle.lam = 0; }

/* ---- switching between the host and the CPU ------------------------------------- */
static void park(int why)
{
    cpu.stop = why;
    cpu.in_cpu = 0;
    swapcontext(&cpu.cpu, &cpu.host);
    cpu.in_cpu = 1;
}

static void resume(void)
{
    if (!cpu.started || cpu.hung) return;
    cpu.stop = STOP_NONE;
    swapcontext(&cpu.host, &cpu.cpu);
}

/* ---- interrupts -------------------------------------------------------------------- */
/* The board is hung until the next power-on: the running code is abandoned where it is
 * (main's context is never resumed; ISRs on the host's stack are left by longjmp). */
static void stop_forever(void)
{
    cpu.hung = 1;
    if (cpu.on_host) _longjmp(cpu.escape, 1);
    for (;;) park(STOP_HUNG);       /* never resumed: power_on starts a new context */
}

static void hang(const char *what)
{
    hil_finding("endless-loop in %s: %s = the board hangs until reset", cpu.isr_name[cpu.frame_vector[cpu.depth - 1]]
                ? cpu.isr_name[cpu.frame_vector[cpu.depth - 1]] : "an interrupt", what);
    stop_forever();
}

static void deliver(int vector)
{
    int slot = vector / 2;           /* IAR numbers vectors by byte offset */
    void (*isr)(void) = cpu.isr[slot];
    if (isr == NULL) {
        hil_finding("unhandled-interrupt in the vector table: vector %d = requested and enabled, but the "
                    "firmware has no ISR for it (the CPU would jump through an unprogrammed vector)", vector);
        stop_forever();
    }
    if (cpu.depth >= MAX_DEPTH) return;   /* nesting this deep: wait until one returns */
    periph_serviced(vector);
    cpu.frame_sr[cpu.depth] = cpu.sr;
    cpu.frame_vector[cpu.depth] = slot;
    cpu.isr_blocks[cpu.depth] = 0;
    cpu.depth++;
    cpu.sr = 0;                     /* SLAU049F 2.2.3: the SR is cleared, ending any LPM */
    isr();
    periph_flush();                 /* act on the ISR's last register write */
    cpu.depth--;
    proxy_add(&proxy_isr[slot], cpu.isr_blocks[cpu.depth]);
    cpu.sr = cpu.frame_sr[cpu.depth];   /* RETI */
    if (cpu.depth == 0) idle_reset();
}

/* Deliver, highest priority first, every request that is enabled now. */
static void take_interrupts(void)
{
    uint64_t runs = 0;
    while (!cpu.hung && (cpu.sr & SR_GIE)) {
        int vector = periph_pending_vector();
        if (vector < 0) return;
        if (++runs > cpu.max_isr_runs) {
            cpu.frame_vector[cpu.depth] = vector / 2;
            cpu.depth++;
            hang("the interrupt flag is never cleared");
        }
        deliver(vector);
    }
}

/* Called by the peripherals when something may have raised a request. */
HIL_HIDDEN void cpu_take_interrupts(void)
{
    if (cpu.in_cpu) return;          /* the firmware's own write: taken at its next block */
    if (!cpu.started || cpu.hung || !(cpu.sr & SR_GIE) || periph_pending_vector() < 0) return;
    /* Main is parked at a block: the interrupts run now, on the host's stack rather than
     * main's (where an ISR's frame sits changes nothing the firmware can see), which
     * spares two context switches per interrupt. */
    cpu.in_cpu = cpu.on_host = 1;
    if (_setjmp(cpu.escape) == 0) take_interrupts();
    cpu.in_cpu = cpu.on_host = 0;
}

HIL_HIDDEN uint64_t cpu_now_ticks(void) { return cpu.aclk_ticks; }

/* ---- the block hook ---------------------------------------------------------------- */
HIL_HIDDEN void hil_block(uintptr_t pc, uintptr_t sp)
{
    if (!cpu.in_cpu) return;         /* firmware code outside the CPU: a constructor at load */
    uint64_t cs[6];                  /* this block's: an ISR taken below writes hil_cs again */
    memcpy(cs, hil_cs, sizeof cs);
    cpu.blocks_total++;
    cpu.last_pc = pc;
    periph_flush();
    if (cpu.spin) {
        /* Called from an empty endless loop (on_spin): it can only spin, so the CPU stays
         * here, taking interrupts, which is all the loop would let happen. */
        cpu.spin = 0;
        if (cpu.depth > 0) hang("an empty endless loop: the interrupt never returns");
        for (;;) {
            take_interrupts();
            park(STOP_IDLE);
        }
    }
    if (cpu.depth > 0) {
        if (++cpu.isr_blocks[cpu.depth - 1] > cpu.budget_isr) hang("the interrupt never returns");
        if (cpu.sr & SR_GIE) take_interrupts();      /* nesting, where the ISR enabled it */
        return;
    }
    for (;;) {
        take_interrupts();
        if (++cpu.main_blocks > cpu.budget_main) {
            park(STOP_BUDGET);
            continue;
        }
        if (idle_matches(pc, sp, cs)) {
            park(STOP_IDLE);
            continue;
        }
        if (++idle.lam >= idle.power) {
            idle_checkpoint(pc, sp, cs);
            idle.power *= 2;
            idle.lam = 0;
        }
        return;
    }
}

/* The hook's entry: keep the callee-saved registers (part of main's state), then call
 * hil_block(return address, caller's stack pointer). x86-64 System V. */
__asm__(".text\n"
        ".globl __sanitizer_cov_trace_pc\n"
        ".hidden __sanitizer_cov_trace_pc\n"
        ".type __sanitizer_cov_trace_pc, @function\n"
        "__sanitizer_cov_trace_pc:\n"
        "    movq %rbx, hil_cs+0(%rip)\n"
        "    movq %rbp, hil_cs+8(%rip)\n"
        "    movq %r12, hil_cs+16(%rip)\n"
        "    movq %r13, hil_cs+24(%rip)\n"
        "    movq %r14, hil_cs+32(%rip)\n"
        "    movq %r15, hil_cs+40(%rip)\n"
        "    movq (%rsp), %rdi\n"
        "    leaq 8(%rsp), %rsi\n"
        "    jmp hil_block\n"
        ".size __sanitizer_cov_trace_pc, .-__sanitizer_cov_trace_pc\n");

/* ---- the status register: intrinsics of IAR EW430 and msp430-gcc ------------------- */
static void low_power(void)
{
    /* LPM entry parks main until an ISR clears CPUOFF in the SR it returns to. */
    while ((cpu.sr & SR_CPUOFF) && cpu.depth == 0 && !cpu.hung) {
        take_interrupts();
        if (cpu.sr & SR_CPUOFF) park(STOP_LPM);
    }
}

HIL_HIDDEN uint16_t __hil_bis_sr(uint16_t bits)
{
    uint16_t old = cpu.sr;
    cpu.sr |= bits;
    low_power();
    return old;
}

HIL_HIDDEN uint16_t __hil_bic_sr(uint16_t bits)
{
    uint16_t old = cpu.sr;
    cpu.sr &= (uint16_t)~bits;
    return old;
}

HIL_HIDDEN uint16_t __hil_bis_sr_on_exit(uint16_t bits)
{
    if (cpu.depth == 0) return __hil_bis_sr(bits);
    uint16_t old = cpu.frame_sr[cpu.depth - 1];
    cpu.frame_sr[cpu.depth - 1] |= bits;
    return old;
}

HIL_HIDDEN uint16_t __hil_bic_sr_on_exit(uint16_t bits)
{
    if (cpu.depth == 0) return __hil_bic_sr(bits);
    uint16_t old = cpu.frame_sr[cpu.depth - 1];
    cpu.frame_sr[cpu.depth - 1] &= (uint16_t)~bits;
    return old;
}

HIL_HIDDEN uint16_t __hil_get_sr(void) { return cpu.sr; }
HIL_HIDDEN void __hil_set_interrupt_state(uint16_t state) { cpu.sr = (uint16_t)((cpu.sr & ~SR_GIE) | (state & SR_GIE)); }
HIL_HIDDEN void __hil_eint(void) { cpu.sr |= SR_GIE; }
HIL_HIDDEN void __hil_dint(void) { cpu.sr &= (uint16_t)~SR_GIE; }
HIL_HIDDEN void __hil_nop(void) {}
HIL_HIDDEN void __hil_delay_cycles(uint32_t cycles) { (void)cycles; }
HIL_HIDDEN void __hil_low_power_mode(uint16_t bits) { __hil_bis_sr((uint16_t)(bits | SR_GIE)); }

/* ---- power-on ------------------------------------------------------------------------ */
static void cpu_entry(void)
{
    cpu.in_cpu = 1;
    main();
    /* main returned: the C start-up code loops for ever, interrupts still served */
    hil_finding("main-returned in main: main() = returned; the board idles, its interrupts still served");
    for (;;) {
        take_interrupts();
        park(STOP_RETURNED);
    }
}

static void fatal(const char *what)
{
    fprintf(stderr, "native board: %s\n", what);
    fflush(stderr);
    _exit(70);
}

static void install_crash_handlers(void);

static void load(void)
{
    static int loaded;
    if (loaded) return;
    loaded = 1;
    long page = sysconf(_SC_PAGESIZE);
    char *map = mmap(NULL, STACK_BYTES + (size_t)page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (map == MAP_FAILED) fatal("cannot map main()'s stack");
    mprotect(map, (size_t)page, PROT_NONE);         /* guard page: an overflow faults */
    cpu.stack = map + page;
    cpu.pristine = malloc(fw_bytes() + 1);
    if (cpu.pristine == NULL) fatal("out of memory");
    memcpy(cpu.pristine, __hil_fw_start, fw_bytes());
    for (const struct hil_vector *const *p = __start_hil_vectors; p && p < __stop_hil_vectors; p++) {
        const struct hil_vector *v = *p;
        if (v->number / 2 < N_VECTORS) {
            cpu.isr[v->number / 2] = v->isr;
            cpu.isr_name[v->number / 2] = v->name;
        }
    }
    install_crash_handlers();
}

/* Power on: registers to their PUC values, statics as loaded, main() from its start;
 * returns when main parks (idle, in a low-power mode or out of budget). */
int hil_power_on(void)
{
    load();
    memcpy(__hil_fw_start, cpu.pristine, fw_bytes());
    periph_reset();
    cpu.sr = 0;
    cpu.depth = 0;
    cpu.hung = 0;
    cpu.aclk_ticks = 0;
    idle_reset();
    getcontext(&cpu.cpu);
    cpu.cpu.uc_stack.ss_sp = cpu.stack;
    cpu.cpu.uc_stack.ss_size = STACK_BYTES;
    cpu.cpu.uc_link = NULL;
    makecontext(&cpu.cpu, cpu_entry, 0);
    cpu.started = 1;
    cpu.main_blocks = 0;
    resume();
    proxy_add(&proxy_main, cpu.main_blocks);
    return cpu.stop;
}

void hil_configure(uint64_t budget_main, uint64_t budget_isr, uint64_t max_isr_runs)
{
    cpu.budget_main = budget_main;
    cpu.budget_isr = budget_isr;
    cpu.max_isr_runs = max_isr_runs;
}

/* Bytes on UART0 RX, one at a time: each is a request the CPU takes if enabled. */
void hil_rx(const uint8_t *data, size_t n)
{
    for (size_t k = 0; k < n && !cpu.hung; k++) {
        periph_rx(data[k]);
        cpu_take_interrupts();
    }
}

/* A barrier's pass of main: main runs until it is idle, in a low-power mode, or has
 * spent its block budget. Returns why it stopped. */
int hil_main_pass(void)
{
    if (!cpu.started || cpu.hung) return STOP_HUNG;
    cpu.main_blocks = 0;
    resume();
    proxy_add(&proxy_main, cpu.main_blocks);
    return cpu.stop;
}

void hil_advance(uint64_t aclk_ticks)
{
    cpu.aclk_ticks = periph_advance(aclk_ticks, cpu.aclk_ticks);
}

HIL_HIDDEN void hil_set_now(uint64_t ticks) { cpu.aclk_ticks = ticks; }

uint64_t hil_aclk_ticks(void) { return cpu.aclk_ticks; }
int hil_hung(void) { return cpu.hung; }
uint64_t hil_blocks(void) { return cpu.blocks_total; }
int hil_sr(void) { return cpu.sr; }

/* The timing proxy of one vector (-1: main): runs, total, worst, median blocks. */
void hil_proxy(int vector, uint64_t out[4])
{
    struct proxy *p = vector < 0 ? &proxy_main : &proxy_isr[vector / 2];
    out[0] = p->runs; out[1] = p->total; out[2] = p->worst; out[3] = 0;
    uint64_t seen = 0;
    for (unsigned k = 0; k <= HIST && p->runs; k++) {
        seen += p->hist[k];
        if (2 * seen >= p->runs) { out[3] = k; break; }
    }
}

/* A new board's figures start from nothing (a power-on within a run keeps them). */
void hil_proxy_reset(void)
{
    memset(proxy_isr, 0, sizeof proxy_isr);
    memset(&proxy_main, 0, sizeof proxy_main);
    cpu.blocks_total = 0;
}

const char *hil_vector_isr(int vector) { return vector / 2 < N_VECTORS ? cpu.isr_name[vector / 2] : NULL; }

/* ---- crashes --------------------------------------------------------------------------- */
/* Signal handlers are the process's: each board library (a process may load several)
 * keeps the one it replaced and hands on a signal that is not its own. */
static struct sigaction previous[NSIG];

static void on_crash(int sig, siginfo_t *info, void *context)
{
    ucontext_t *uc = context;
    if (!cpu.in_cpu) {              /* not this board's fault: the fault repeats under the old handler */
        sigaction(sig, &previous[sig], NULL);
        return;
    }
    uintptr_t pc = (uintptr_t)uc->uc_mcontext.gregs[REG_RIP];
    uintptr_t fault = (uintptr_t)info->si_addr;
    const char *what = sig == SIGSEGV ? "SIGSEGV (invalid memory access)" : sig == SIGFPE
        ? "SIGFPE (arithmetic fault: integer division by zero?)" : sig == SIGBUS ? "SIGBUS" : sig == SIGILL
        ? "SIGILL (illegal instruction)" : "a fatal signal";
    char line[512];
    int stack = fault >= (uintptr_t)cpu.stack - 65536 && fault < (uintptr_t)cpu.stack;
    const char *fn = hil_function_at(pc), *caller = hil_function_at(cpu.last_pc);
    int n = snprintf(line, sizeof line, "native board: the firmware crashed: %s%s in %s%s%s\n", what,
                     stack ? ", a stack overflow of main()'s stack" : "",
                     fn ? fn : caller ? caller : "code outside the firmware",
                     fn || !caller ? "" : " (in the board's runtime, called from there)",
                     cpu.depth ? " (in an interrupt)" : "");
    if (n > 0) { ssize_t w = write(2, line, (size_t)n); (void)w; }
    signal(sig, SIG_DFL);
    raise(sig);
}

/* An empty endless loop ("for (;;) {}", "while (1);", or a loop whose exit the optimiser
 * proved impossible) is one jump to itself, a block gcc gives no hook: the CPU would never
 * come back. A timer on the process's CPU time looks at where it is; at such a jump, in
 * the firmware, it makes the loop call the hook once, which never returns to it (the
 * loop has no effect but spinning: docs/native-board.md). */
static void on_spin(int sig, siginfo_t *info, void *context)
{
    ucontext_t *uc = context;
    if (!cpu.in_cpu) {              /* another board's, or nobody's */
        struct sigaction *old = &previous[sig];
        if ((old->sa_flags & SA_SIGINFO) && old->sa_sigaction) old->sa_sigaction(sig, info, context);
        else if (!(old->sa_flags & SA_SIGINFO) && old->sa_handler != SIG_DFL && old->sa_handler != SIG_IGN)
            old->sa_handler(sig);
        return;
    }
    uintptr_t pc = (uintptr_t)uc->uc_mcontext.gregs[REG_RIP];
    if (hil_function_at(pc) == NULL) return;
    const unsigned char *code = (const unsigned char *)pc;
    int32_t rel32;
    memcpy(&rel32, code + 1, 4);
    if (!((code[0] == 0xEB && code[1] == 0xFE) || (code[0] == 0xE9 && rel32 == -5))) return;
    cpu.spin = 1;
    greg_t sp = uc->uc_mcontext.gregs[REG_RSP] - 8;
    *(uintptr_t *)sp = pc;                          /* as if the loop had called the hook */
    uc->uc_mcontext.gregs[REG_RSP] = sp;
    uc->uc_mcontext.gregs[REG_RIP] = (greg_t)(uintptr_t)__sanitizer_cov_trace_pc;
}

static void install_crash_handlers(void)
{
    static char alt[65536];
    stack_t ss = {.ss_sp = alt, .ss_size = sizeof alt, .ss_flags = 0};
    sigaltstack(&ss, NULL);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_crash;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigaction(SIGSEGV, &sa, &previous[SIGSEGV]);
    sigaction(SIGFPE, &sa, &previous[SIGFPE]);
    sigaction(SIGBUS, &sa, &previous[SIGBUS]);
    sigaction(SIGILL, &sa, &previous[SIGILL]);
    struct sigaction spin;
    memset(&spin, 0, sizeof spin);
    spin.sa_sigaction = on_spin;
    spin.sa_flags = SA_SIGINFO | SA_RESTART;
    sigaction(SIGVTALRM, &spin, &previous[SIGVTALRM]);
    struct itimerval every = {{0, 2000}, {0, 2000}};   /* 2 ms of CPU time */
    setitimer(ITIMER_VIRTUAL, &every, NULL);
}

/* exit() and abort(): on the target the C start-up code loops for ever after exit; the
 * board does the same (abort is a finding too). */
HIL_HIDDEN void __hil_exit(int16_t status)
{
    hil_finding("exit in the firmware: exit(%d) = called; the board idles", status);
    stop_forever();
}

HIL_HIDDEN void __hil_abort(void)
{
    hil_finding("abort in the firmware: abort() = called; the board idles");
    stop_forever();
}

void hil_set_analog(double a0_v, double a1_v, double a2_v, double a3_v)
{
    const double v[4] = {a0_v, a1_v, a2_v, a3_v};
    periph_set_analog(v);
}

int hil_set_digital(int port, int bit, int level) { return periph_drive_pin(port, bit, level); }
