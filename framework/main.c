#include <stdio.h>
int main(void) { puts("facegraph 0.1.0"); return 0; }
