# Writes OUT (a C++ file defining granflow::kGitCommit) from the source tree's HEAD, run at
# every build so that summary.json and --version name the commit actually built, with "-dirty"
# when tracked files differ from it. configure_file rewrites OUT only when the text changes,
# so an unchanged commit recompiles nothing.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY "${SRC}"
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT commit)
  set(commit "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY "${SRC}"
                  OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(changes)
    string(APPEND commit "-dirty")
  endif()
endif()
file(WRITE "${OUT}.tmp"
     "// Generated at build time by cmake/git_commit.cmake: do not edit.\n"
     "#include \"granflow/core/version.hpp\"\n"
     "namespace granflow {\nconst char* const kGitCommit = \"${commit}\";\n}  // namespace granflow\n")
configure_file("${OUT}.tmp" "${OUT}" COPYONLY)
file(REMOVE "${OUT}.tmp")
