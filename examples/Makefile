# Build the C example against the committed header (no eomgen needed to compile it).
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror

.PHONY: run
rk4_spring_pendulum: rk4_spring_pendulum.c ../generated/spring_pendulum/spring_pendulum.h
	$(CC) $(CFLAGS) rk4_spring_pendulum.c -o $@ -lm

run: rk4_spring_pendulum
	./rk4_spring_pendulum
