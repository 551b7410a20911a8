/* listen.c PORTFILE SECONDS - a local listener for test_hostile.sh: binds
 * 127.0.0.1 on a free port, writes the port to PORTFILE, and waits up to
 * SECONDS for a connection. Prints "connected" and exits 1 when anything
 * connects, exits 0 when nothing did. Only ever loopback. */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc != 3) { fprintf(stderr, "usage: listen PORTFILE SECONDS\n"); return 2; }
    int s = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = 0, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t len = sizeof a;
    if (s < 0 || bind(s, (struct sockaddr *)&a, sizeof a) || listen(s, 4) || getsockname(s, (struct sockaddr *)&a, &len)) {
        perror("listen");
        return 2;
    }
    FILE *f = fopen(argv[1], "w");
    if (!f) { perror(argv[1]); return 2; }
    fprintf(f, "%d\n", ntohs(a.sin_port));
    fclose(f);
    struct pollfd p = {.fd = s, .events = POLLIN};
    if (poll(&p, 1, atoi(argv[2]) * 1000) > 0) {
        printf("connected\n");
        return 1;
    }
    return 0;
}
