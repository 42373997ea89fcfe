# Sanitizer builds (tools/check --sanitize builds build-asan and build-tsan with this).
# QUADTRACK_SANITIZE: empty (none), "address,undefined" (ASan+UBSan) or "thread" (TSan).
# The flags go on every target of the tree, tests and programs alike; the prebuilt
# Debian libraries (yaml-cpp, libspdlog, libpcap) stay uninstrumented.
set(QUADTRACK_SANITIZE "" CACHE STRING "Sanitizers: empty, address,undefined or thread")
set_property(CACHE QUADTRACK_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")

if(QUADTRACK_SANITIZE)
  if(NOT QUADTRACK_SANITIZE MATCHES "^(address,undefined|address|undefined|thread)$")
    message(FATAL_ERROR "QUADTRACK_SANITIZE=${QUADTRACK_SANITIZE}: use address,undefined or thread")
  endif()
  # -O1: the whole tree compiles faster than at -O3 and the tests still run at a
  # usable speed. -g1 (line tables only) is enough for file:line in the reports.
  # -UNDEBUG: the asserts run too.
  add_compile_options(-fsanitize=${QUADTRACK_SANITIZE} -fno-omit-frame-pointer -O1 -g1 -UNDEBUG)
  add_link_options(-fsanitize=${QUADTRACK_SANITIZE})
  if(QUADTRACK_SANITIZE MATCHES "address")
    # Asio's known ASan false positive (alloc-dealloc-mismatch, operator new vs free):
    # Asio 1.22 sets ASIO_HAS_STD_ALIGNED_ALLOC from a libstdc++ macro that exists only
    # once a standard header was included, so a file that includes asio first gets
    # operator new/delete for handler memory and the others aligned_alloc/free; the
    # linker keeps one copy of each inline function (upstream issues #999, #1082). One
    # value for every file, the one most files already had.
    add_compile_definitions(ASIO_HAS_STD_ALIGNED_ALLOC=1)
  endif()
  if(QUADTRACK_SANITIZE MATCHES "undefined")
    # A UBSan report fails the test (it only prints and goes on otherwise).
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
