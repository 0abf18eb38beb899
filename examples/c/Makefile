# Builds and runs home.c against the static library of vdcgen-ffi (release).
#   make            # cargo build + cc + ./home
#   make PROFILE=debug
#   make shared     # against the shared library (libvdcgen_ffi.so), found at run time through
#                   # the rpath written into the program: no LD_LIBRARY_PATH needed. A program
#                   # linked with -lvdcgen_ffi and no rpath needs LD_LIBRARY_PATH (or the
#                   # library installed in a directory the loader searches).
PROFILE ?= release
ROOT := ../..
LIB := $(ROOT)/target/$(PROFILE)/libvdcgen_ffi.a
LIBDIR := $(abspath $(ROOT)/target/$(PROFILE))
CARGO_FLAGS := $(if $(filter release,$(PROFILE)),--release,)
CFLAGS ?= -std=c99 -O2 -Wall -Wextra
LDLIBS := -lm -lpthread -ldl

run: home
	./home

home: home.c $(ROOT)/ffi/include/vdcgen.h lib
	$(CC) $(CFLAGS) -I$(ROOT)/ffi/include home.c $(LIB) $(LDLIBS) -o $@

home-shared: home.c $(ROOT)/ffi/include/vdcgen.h lib
	$(CC) $(CFLAGS) -I$(ROOT)/ffi/include home.c -L$(LIBDIR) -lvdcgen_ffi -Wl,-rpath,$(LIBDIR) $(LDLIBS) -o $@

shared: home-shared
	./home-shared

lib:
	cargo build -p vdcgen-ffi $(CARGO_FLAGS)

clean:
	rm -f home home-shared

.PHONY: run shared lib clean
