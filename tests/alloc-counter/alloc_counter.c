/* A heap-allocation counter to preload (LD_PRELOAD) under a host process: every malloc, calloc,
 * realloc, posix_memalign, aligned_alloc, memalign, valloc and free of the process, its FMU
 * libraries' included, goes through these definitions (glibc resolves the preloaded library's
 * symbols first) to glibc's own __libc_* allocator. Between alloc_counter_start() and
 * alloc_counter_stop() each allocation (not free) is counted and the size of the first one kept;
 * the host finds the two functions with dlsym. Test only (tests/tests/no_alloc_in_step.rs). */
#include <stdatomic.h>
#include <stddef.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
extern void *__libc_valloc(size_t);
extern void __libc_free(void *);

static atomic_int counting;
static atomic_ulong allocations;
static atomic_ulong first_size;

static void count(size_t n) {
    if (atomic_load_explicit(&counting, memory_order_relaxed)) {
        if (atomic_fetch_add(&allocations, 1) == 0) {
            atomic_store(&first_size, n);
        }
    }
}

void *malloc(size_t n) {
    count(n);
    return __libc_malloc(n);
}
void *calloc(size_t k, size_t n) {
    count(k * n);
    return __libc_calloc(k, n);
}
void *realloc(void *p, size_t n) {
    count(n);
    return __libc_realloc(p, n);
}
void *memalign(size_t a, size_t n) {
    count(n);
    return __libc_memalign(a, n);
}
void *aligned_alloc(size_t a, size_t n) {
    count(n);
    return __libc_memalign(a, n);
}
int posix_memalign(void **out, size_t a, size_t n) {
    count(n);
    void *p = __libc_memalign(a, n);
    if (p == NULL) {
        return 12; /* ENOMEM */
    }
    *out = p;
    return 0;
}
void *valloc(size_t n) {
    count(n);
    return __libc_valloc(n);
}
void free(void *p) {
    __libc_free(p);
}

void alloc_counter_start(void) {
    atomic_store(&allocations, 0);
    atomic_store(&first_size, 0);
    atomic_store(&counting, 1);
}

/* Stops counting; the number of allocations since alloc_counter_start, and in *first the size
 * of the first of them. */
unsigned long alloc_counter_stop(unsigned long *first) {
    atomic_store(&counting, 0);
    *first = atomic_load(&first_size);
    return atomic_load(&allocations);
}
