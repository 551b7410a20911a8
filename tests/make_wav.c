/* make_wav.c - make_wav OUT.wav: the synthetic WAV of wav.h, for the shell tests. */
#include "wav.h"

int main(int argc, char **argv) { return argc == 2 ? -write_test_wav(argv[1]) : 2; }
