# Argument checks shared by tools/sweep_parallel.sh and tools/sweep_slurm.sh (sourced;
# $prog names the script in messages). Each check prints one line and returns 1 on a bad
# argument, so the caller exits 2 before it runs, writes or submits anything. Bash only
# (no external command: they work with any PATH).

max_shards=10000  # N: each shard is a file the merge holds open, and a Slurm array task

# Text of an argument for a message: one line, control bytes as '?'.
shown() { printf '%s' "${1//[^[:print:]]/?}"; }

# count_arg NAME VALUE MAX: prints VALUE as a decimal integer in [1, MAX] (leading zeros
# read as decimal, so 010 is 10, never octal 8), or says why not.
count_arg() {
  local name=$1 v=$2 max=$3
  case $v in
    '' | *[!0-9]*) echo "$prog: $name must be a positive decimal integer, got '$(shown "$v")'" >&2; return 1 ;;
  esac
  v=${v#"${v%%[!0]*}"}
  if [ -z "$v" ] || [ "${#v}" -gt "${#max}" ] || [ "$v" -gt "$max" ]; then
    echo "$prog: $name must be between 1 and $max, got '$(shown "$2")'" >&2
    return 1
  fi
  echo "$v"
}

# no_parallel_braces NAME VALUE: GNU parallel replaces {}, {.}, {/}, {#}, {= ... =} and
# the like anywhere in its command, so a path holding '{...}' is refused.
no_parallel_braces() {
  case $2 in
    *'{'*'}'*) echo "$prog: $1 '$(shown "$2")' holds '{...}', which GNU parallel would replace: rename it" >&2; return 1 ;;
  esac
}

# check_paths STUDY OUT: the study a readable regular file, OUT a file name in an
# existing writable folder (not a folder itself).
check_paths() {
  local study=$1 out=$2 dir
  [ -n "$study" ] || { echo "$prog: STUDY is empty" >&2; return 1; }
  [ -n "$out" ] || { echo "$prog: OUT is empty (the merged CSV's file name)" >&2; return 1; }
  case $study$out in
    *[[:cntrl:]]*) echo "$prog: STUDY or OUT holds a control character (a newline?): '$(shown "$study")' '$(shown "$out")'" >&2; return 1 ;;
  esac
  if [ ! -e "$study" ]; then echo "$prog: STUDY '$(shown "$study")': no such file" >&2; return 1
  elif [ -d "$study" ]; then echo "$prog: STUDY '$(shown "$study")' is a folder, not a study file" >&2; return 1
  elif [ ! -f "$study" ]; then echo "$prog: STUDY '$(shown "$study")' is not a regular file" >&2; return 1
  elif [ ! -r "$study" ]; then echo "$prog: STUDY '$(shown "$study")' cannot be read (no permission)" >&2; return 1
  fi
  case $out in */ | */. | */.. | . | ..) echo "$prog: OUT '$(shown "$out")' names a folder, not a file" >&2; return 1 ;; esac
  if [ -d "$out" ]; then echo "$prog: OUT '$(shown "$out")' is a folder, not a file" >&2; return 1; fi
  dir=${out%/*}
  [ "$dir" != "$out" ] || dir=.
  [ -n "$dir" ] || dir=/
  if [ ! -d "$dir" ]; then echo "$prog: OUT's folder '$(shown "$dir")' does not exist" >&2; return 1
  elif [ ! -w "$dir" ] || [ ! -x "$dir" ]; then echo "$prog: OUT's folder '$(shown "$dir")' is not writable" >&2; return 1
  fi
}

# check_study GALLOP STUDY: the study parses (`gallop columns` reads it, computing
# nothing); else gallop's own line, naming the file and line.
check_study() {
  local err
  if ! err=$("$1" columns "$2" 2>&1 >/dev/null); then
    err=${err%%$'\n'*}
    echo "${err:-$prog: gallop columns $(shown "$2") failed}" >&2
    return 1
  fi
}
