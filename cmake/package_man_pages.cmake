# Run by CPack on the staged files before it builds a package (CPACK_PRE_BUILD_SCRIPTS):
# manual pages are shipped compressed with `gzip -9n`, as Debian's policy (12.1) asks and as
# man reads them; -n leaves the time stamp out, so that two builds give the same package.
file(GLOB_RECURSE pages "${CPACK_TEMPORARY_DIRECTORY}/*/share/man/man[1-9]/*.[1-9]")
foreach(page IN LISTS pages)
  execute_process(COMMAND gzip -9nf "${page}" RESULT_VARIABLE failed)
  if(failed)
    message(FATAL_ERROR "gzip -9n ${page} failed")
  endif()
endforeach()
