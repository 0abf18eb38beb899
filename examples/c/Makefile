# Builds and runs home.c against the static library of vdcgen-ffi (release).
#   make            # cargo build + cc + ./home
#   make PROFILE=debug
PROFILE ?= release
ROOT := ../..
LIB := $(ROOT)/target/$(PROFILE)/libvdcgen_ffi.a
CARGO_FLAGS := $(if $(filter release,$(PROFILE)),--release,)
CFLAGS ?= -std=c99 -O2 -Wall -Wextra
LDLIBS := -lm -lpthread -ldl

run: home
	./home

home: home.c $(ROOT)/ffi/include/vdcgen.h lib
	$(CC) $(CFLAGS) -I$(ROOT)/ffi/include home.c $(LIB) $(LDLIBS) -o $@

lib:
	cargo build -p vdcgen-ffi $(CARGO_FLAGS)

clean:
	rm -f home

.PHONY: run lib clean
