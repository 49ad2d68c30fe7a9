// A full disk by fault injection (the test machine cannot mount a small file system): preloaded
// with LD_PRELOAD, write(2) to any file whose path contains $SLTUNE_FAIL_WRITE fails with ENOSPC,
// as it would once the disk is full. Every other write goes through.
#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" ssize_t write(int fd, const void* buf, size_t count) {
  using Write = ssize_t (*)(int, const void*, size_t);
  static const auto real_write = reinterpret_cast<Write>(dlsym(RTLD_NEXT, "write"));
  const char* match = getenv("SLTUNE_FAIL_WRITE");
  if (match != nullptr && *match != '\0' && fd > 2) {
    char link[64], path[PATH_MAX];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    const ssize_t n = readlink(link, path, sizeof path - 1);
    if (n > 0) {
      path[n] = '\0';
      if (strstr(path, match) != nullptr) {
        errno = ENOSPC;
        return -1;
      }
    }
  }
  return real_write(fd, buf, count);
}
