#include <stdio.h>
int main(void) { puts("demtrace"); return 0; }
