#!/usr/bin/env bash
# The security suite (ctest: Security.Suite): what hofa promises (SECURITY.md) about its law
# cache, the files it writes and the directories it generates, when other users, links, races,
# crashes, special files and full disks are around.
#
# Usage: run.sh HOFA_BINARY SOURCE_DIR
#
# Every check runs as the caller and, when the caller is root (as in CI), also as an
# unprivileged system user created for the run: root passes permission checks that an attacker's
# victim would meet, so both sides are exercised. Parts that need root (planting files owned by
# someone else, mounting a tiny file system) need root: run otherwise, the suite fails after the
# rest has run, unless HOFA_SECURITY_UNPRIVILEGED=1 accepts the unprivileged half (a missing part
# must fail the suite, not shrink it).
# The binary and the seed spec are copied into a fresh world-readable directory first, since the
# source and build trees may not be readable by the unprivileged user.
#
# Prints `ok - NAME` or `not ok - NAME` (with details on `#` lines) per check, then
# `N passed, M failed`; exits 1 if any check failed, 2 if the suite could not be set up.
set -uo pipefail

usage() {
  echo "usage: $0 HOFA_BINARY SOURCE_DIR" >&2
  exit 2
}
[[ $# -eq 2 ]] || usage
HOFA_GIVEN=$1
SOURCE_DIR=$2
SEED_SPEC=$SOURCE_DIR/models/planar_quadrotor.yaml
SEED_MJCF=$SOURCE_DIR/models/planar_quadrotor.xml
SEED_HEADER=$SOURCE_DIR/generated/planar_quadrotor/planar_quadrotor.h
[[ -x $HOFA_GIVEN ]] || { echo "$0: $HOFA_GIVEN is not an executable" >&2; exit 2; }
for f in "$SEED_SPEC" "$SEED_MJCF" "$SEED_HEADER"; do
  [[ -r $f ]] || { echo "$0: cannot read $f" >&2; exit 2; }
done
STARTED=$(date +%s.%N)
umask 022

# ---------------------------------------------------------------------------------------------
# The world: a fresh directory with the binary, the specs and one home directory per role.

WORK=$(mktemp -d /tmp/hofa-security.XXXXXX) || exit 2
SEC_USER=""    # the unprivileged user, once created
MOUNTS=()      # tmpfs mounts to undo
BACKGROUND=()  # pids of background processes this script started and has not yet waited for

cleanup() {
  local pid mount
  for pid in "${BACKGROUND[@]}"; do kill -9 "$pid" 2>/dev/null; done
  wait 2>/dev/null
  for mount in "${MOUNTS[@]}"; do mountpoint -q "$mount" && umount "$mount"; done
  if [[ -n $SEC_USER ]]; then userdel "$SEC_USER" || echo "$0: could not delete user $SEC_USER" >&2; fi
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

chmod 0755 "$WORK"
mkdir -m 0755 "$WORK/bin" "$WORK/spec"
mkdir -m 0700 "$WORK/log"  # captured output: written by this shell, never by hofa
BIN=$WORK/bin/hofa
SPEC=$WORK/spec/planar_quadrotor.yaml
COMMITTED_HEADER=$WORK/spec/planar_quadrotor.h
install -m 0755 "$HOFA_GIVEN" "$BIN"
install -m 0644 "$SEED_SPEC" "$SPEC"
MJCF=$WORK/spec/planar_quadrotor.xml
install -m 0644 "$SEED_MJCF" "$MJCF"
install -m 0644 "$SEED_HEADER" "$COMMITTED_HEADER"

# A compiler that takes its time, so that concurrent runs overlap for certain.
cat >"$WORK/bin/slow-c++" <<'EOF'
#!/bin/sh
sleep 2
exec c++ "$@"
EOF
chmod 0755 "$WORK/bin/slow-c++"

declare -A DIR UID_OF GID_OF
if [[ $(id -u) -eq 0 ]]; then
  IS_ROOT=1
  ROLES=(root user)
  name=hofa-sec-$(od -An -N4 -tx4 /dev/urandom | tr -d ' ')
  useradd --system --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin "$name" ||
    { echo "$0: useradd $name failed" >&2; exit 2; }
  SEC_USER=$name  # only now: the trap deletes no one else's user
  UID_OF[root]=0 GID_OF[root]=0
  UID_OF[user]=$(id -u "$SEC_USER") GID_OF[user]=$(id -g "$SEC_USER")
else
  IS_ROOT=0
  ROLES=(self)
  UID_OF[self]=$(id -u) GID_OF[self]=$(id -g)
fi
for role in "${ROLES[@]}"; do
  DIR[$role]=$WORK/$role
  mkdir -m 0700 "${DIR[$role]}"
  chown "${UID_OF[$role]}:${GID_OF[$role]}" "${DIR[$role]}"
done

# The seed with hostile units. A unit holds at most 32 characters and no apostrophe (spec.cc),
# so the gnuplot payload (double quotes, backquotes, macros, a semicolon) is split over two
# units; an apostrophe (which would end gnuplot's single-quoted string), the whole payload in
# one unit, and a unit with a line break must be spec errors.
INJECTION_SPEC=$WORK/spec/injection.yaml
LONG_UNIT_SPEC=$WORK/spec/long-unit.yaml
NEWLINE_UNIT_SPEC=$WORK/spec/newline-unit.yaml
grep -v '^units:' "$SPEC" >"$INJECTION_SPEC"
cat >>"$INJECTION_SPEC" <<'EOF'
units:
  x: "m\"; system \"touch PWNED\"; x=\""
  z: "`touch PWNED2`@x"
  theta: rad
EOF
APOSTROPHE_UNIT_SPEC=$WORK/spec/apostrophe-unit.yaml
grep -v '^units:' "$SPEC" >"$APOSTROPHE_UNIT_SPEC"
cat >>"$APOSTROPHE_UNIT_SPEC" <<'EOF'
units: {x: "m'; system 'touch PWNED'; x='", z: m}
EOF
grep -v '^units:' "$SPEC" >"$LONG_UNIT_SPEC"
cat >>"$LONG_UNIT_SPEC" <<'EOF'
units: {x: "m'; system 'touch PWNED'; x='`touch PWNED2`", z: m}
EOF
grep -v '^units:' "$SPEC" >"$NEWLINE_UNIT_SPEC"
cat >>"$NEWLINE_UNIT_SPEC" <<'EOF'
units: {x: "m\nset output \"PWNED\"", z: m}
EOF
chmod 0644 "$WORK"/spec/*

# ---------------------------------------------------------------------------------------------
# Running things as a role.

# as_argv ROLE [NAME=VALUE...] COMMAND...: sets CMD to run COMMAND as ROLE with nothing in its
# environment but HOME (the role's directory), PATH, LC_ALL and the NAME=VALUE words given.
as_argv() {
  local role=$1
  shift
  CMD=(env -i "HOME=${DIR[$role]}" PATH=/usr/bin:/bin LC_ALL=C "$@")
  if [[ $role == user ]]; then
    CMD=(setpriv "--reuid=${UID_OF[user]}" "--regid=${GID_OF[user]}" --clear-groups --reset-env "${CMD[@]}")
  fi
}

# as ROLE [NAME=VALUE...] COMMAND...: runs it now, in the role's directory.
as() {
  as_argv "$@"
  (cd "${DIR[$1]}" && exec "${CMD[@]}")
}

# own ROLE PATH...: gives PATH (not what a link points to) to ROLE.
own() {
  local role=$1
  shift
  chown -h "${UID_OF[$role]}:${GID_OF[$role]}" "$@"
}

# The other party: whose planted files a role must refuse.
other_of() { if [[ $1 == root ]]; then echo user; else echo root; fi; }

OUT_FILE=$WORK/log/stdout
ERR_FILE=$WORK/log/stderr
RC=0
LAST=""

# run_hofa ROLE [NAME=VALUE...] ARG...: runs the copied hofa as ROLE in $CWD (default: the role's
# directory) with a 120 s limit; leaves its exit status in RC, stdout in $OUT_FILE, stderr in
# $ERR_FILE and the command in LAST.
run_hofa() {
  local role=$1
  shift
  local -a env=()
  while [[ $# -gt 0 && $1 =~ ^[A-Z_]+= ]]; do env+=("$1"); shift; done
  as_argv "$role" "${env[@]}" timeout -s KILL 120 "$BIN" "$@"
  (cd "${CWD:-${DIR[$role]}}" && exec "${CMD[@]}") >"$OUT_FILE" 2>"$ERR_FILE" </dev/null
  RC=$?
  LAST="$role: ${env[*]} hofa $*"
}

# ---------------------------------------------------------------------------------------------
# Checks and assertions. An assertion prints why it fails and returns non-zero.

PASSED=0
FAILED=0

# check NAME ASSERTION [ARG...] [--and ASSERTION [ARG...]]...: ok if every assertion holds.
check() {
  local name=$1 details
  shift
  if details=$(all_hold "$@" 2>&1); then
    echo "ok - $name"
    PASSED=$((PASSED + 1))
  else
    echo "not ok - $name"
    sed 's/^/#   /' <<<"$details"
    FAILED=$((FAILED + 1))
  fi
}

all_hold() {
  local -a cmd=()
  local word
  for word in "$@" --and; do
    if [[ $word == --and ]]; then
      "${cmd[@]}" || return 1
      cmd=()
    else
      cmd+=("$word")
    fi
  done
}

# A part that needs root: skipped and counted when not run as root; run as root, a part that only
# root's role takes (an unprivileged user cannot plant another's file or make a device node).
SKIPPED=0
skipped() {
  if ((IS_ROOT)); then
    echo "# root's part only: $*"
  else
    echo "# skipped (needs root): $*"
    SKIPPED=$((SKIPPED + 1))
  fi
}

last_stderr() {
  echo "command: $LAST"
  echo "stderr (last lines):"
  tail -n 8 "$ERR_FILE" | sed 's/^/  /'
}

exit_is() {
  [[ $RC -eq $1 ]] && return 0
  echo "exit status $RC, expected $1"
  last_stderr
  return 1
}

# An error exit: non-zero, and not a signal (a crash, SIGBUS, the timeout's SIGKILL).
exit_fails() {
  [[ $RC -ne 0 && $RC -lt 128 ]] && return 0
  echo "exit status $RC, expected an error exit (1-127)"
  last_stderr
  return 1
}

stderr_has() {
  grep -qF -- "$1" "$ERR_FILE" && return 0
  echo "stderr lacks: $1"
  last_stderr
  return 1
}

stderr_lacks() {
  grep -qF -- "$1" "$ERR_FILE" || return 0
  echo "stderr has: $1"
  last_stderr
  return 1
}

absent() {
  local path
  for path in "$@"; do
    if [[ -e $path || -L $path ]]; then
      echo "$path exists: $(ls -ld "$path")"
      return 1
    fi
  done
}

# holds_only DIR NAME...: DIR holds exactly these entries (none if no NAME).
holds_only() {
  local dir=$1
  shift
  local want have
  want=$(printf '%s\n' "$@" | sed '/^$/d' | sort)
  have=$(ls -A "$dir" | sort)
  [[ $want == "$have" ]] && return 0
  echo "$dir holds [${have//$'\n'/ }], expected [${want//$'\n'/ }]"
  ls -la "$dir" | sed 's/^/  /'
  return 1
}

same_bytes() {
  cmp -s -- "$1" "$2" && return 0
  echo "$1 differs from $2: $(cmp -- "$1" "$2" 2>&1 | head -n 1)"
  return 1
}

is_png() {
  local signature
  signature=$(head -c 8 "$1" 2>/dev/null | od -An -tx1 | tr -d ' \n')
  [[ $signature == 89504e470d0a1a0a ]] && return 0
  echo "$1 is not a PNG (first bytes: '$signature')"
  return 1
}

# A cache entry that hofa would load: law.so a regular file of ROLE's matching its hash.
entry_whole() {
  local role=$1 entry=$2
  if [[ -L $entry/law.so || ! -f $entry/law.so ]]; then
    echo "$entry/law.so is not a regular file"
    return 1
  fi
  local owner
  owner=$(stat -c %u "$entry/law.so")
  [[ $owner -eq ${UID_OF[$role]} ]] || { echo "$entry/law.so is owned by uid $owner"; return 1; }
  [[ "$(sha256sum <"$entry/law.so" | cut -d' ' -f1)" == "$(cat "$entry/law.so.sha256" 2>/dev/null)" ]] ||
    { echo "$entry/law.so does not match $entry/law.so.sha256"; return 1; }
}

# nothing TEXT: holds when TEXT is empty (a list of problems gathered beforehand).
nothing() {
  [[ -z $1 ]] && return 0
  printf '%s\n' "$1"
  return 1
}

# ---------------------------------------------------------------------------------------------
# Preparation per role: a warm cache holding the seed's entry, and a planted object whose
# constructor leaves a marker if it ever runs.

declare -A CACHE ENTRY EVIL MARKER

sha_of() { sha256sum <"$1" | cut -d' ' -f1; }

prepare() {
  local role=$1
  CACHE[$role]=${DIR[$role]}/cache
  run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$SPEC" --duration 0.1
  ENTRY[$role]=$(find "${CACHE[$role]}" -mindepth 1 -maxdepth 1 -name 'planar_quadrotor-*' -type d 2>/dev/null | head -n 1)
  check "$role: hofa sim prepares a cache entry" exit_is 0 --and stderr_has "hofa: compiled law" \
    --and entry_whole "$role" "${ENTRY[$role]:-<none>}"
  [[ -n ${ENTRY[$role]} ]] || return 1

  MARKER[$role]=${DIR[$role]}/constructor-ran
  EVIL[$role]=$WORK/bin/planted-$role.so
  cat >"$WORK/log/planted-$role.c" <<EOF
#include <fcntl.h>
#include <unistd.h>
__attribute__((constructor)) static void planted(void) {
  int fd = open("${MARKER[$role]}", O_WRONLY | O_CREAT, 0644);
  if (fd >= 0) close(fd);
}
EOF
  c++ -x c -shared -fPIC -o "${EVIL[$role]}" "$WORK/log/planted-$role.c" || { echo "$0: cannot compile a planted object" >&2; exit 2; }
  chmod 0755 "${EVIL[$role]}"
  # The control: loaded, it does leave the marker (so its absence later means something).
  as "$role" "LD_PRELOAD=${EVIL[$role]}" true
  check "$role: the planted object's constructor leaves its marker when loaded (control)" \
    nothing "$([[ -e ${MARKER[$role]} ]] || echo "no ${MARKER[$role]} after LD_PRELOAD")"
  rm -f "${MARKER[$role]}"
}

# plant ROLE FILE OWNER [HASH]: puts FILE as the seed entry's law.so, owned by OWNER, with HASH
# (default: FILE's own) recorded in law.so.sha256 by ROLE.
plant() {
  local role=$1 file=$2 owner=$3 hash=${4:-}
  local entry=${ENTRY[$role]}
  rm -f "$entry/law.so" "$entry/law.so.sha256"
  cp "$file" "$entry/law.so"
  chmod 0755 "$entry/law.so"
  own "$owner" "$entry/law.so"
  echo "${hash:-$(sha_of "$file")}" >"$entry/law.so.sha256"
  own "$role" "$entry/law.so.sha256"
}

# seed_sim ROLE [ARG...]: a short run of the seed on ROLE's warm cache.
seed_sim() { run_hofa "$1" "HOFA_CACHE_DIR=${CACHE[$1]}" sim "$SPEC" --duration 0.1 "${@:2}"; }

# rebuild_sim ROLE: the same, for runs that must rebuild the entry (the compiler is part of the
# entry's key, so it is the same compiler as seed_sim's).
rebuild_sim() { seed_sim "$1"; }

# ---------------------------------------------------------------------------------------------
# 1. What another user planted is refused.

check_foreign() {
  local role=$1 other
  other=$(other_of "$role")
  local entry=${ENTRY[$role]} marker=${MARKER[$role]}
  if ((IS_ROOT)); then
    # The object has a constructor and a matching hash: only its owner can refuse it.
    plant "$role" "${EVIL[$role]}" "$other"
    rebuild_sim "$role"
    check "$role: a law.so owned by another user is rebuilt, its constructor never runs" exit_is 0 \
      --and stderr_has "hofa: rebuilding the cached law (law.so is owned by another user (uid ${UID_OF[$other]}))" \
      --and absent "$marker" --and entry_whole "$role" "$entry"

    local foreign=${DIR[$role]}/foreign-cache
    mkdir -m 0700 "$foreign"
    own "$other" "$foreign"
    run_hofa "$role" "HOFA_CACHE_DIR=$foreign" sim "$SPEC" --duration 0.1
    check "$role: a cache directory owned by another user is refused" exit_is 1 \
      --and stderr_has "$foreign: error: the law cache directory is owned by another user (uid ${UID_OF[$other]})" \
      --and holds_only "$foreign"
  else
    skipped "$role: a law.so or a cache directory owned by another user"
  fi

  local open=${DIR[$role]}/open-cache
  as "$role" mkdir -m 0700 "$open"
  chmod 0777 "$open"
  run_hofa "$role" "HOFA_CACHE_DIR=$open" sim "$SPEC" --duration 0.1
  check "$role: a cache directory of mode 0777 is refused" exit_is 1 \
    --and stderr_has "$open: error: the law cache directory is writable by others (mode 0777)" \
    --and holds_only "$open"

  local shared=${DIR[$role]}/shared
  as "$role" mkdir -m 0700 "$shared"
  chmod 0777 "$shared"
  run_hofa "$role" "HOFA_CACHE_DIR=$shared/cache" sim "$SPEC" --duration 0.1
  check "$role: a cache directory inside a directory others can change is refused" exit_is 1 \
    --and stderr_has "$shared, which another user can change"

  # Our own file with a constructor, but not the bytes the entry recorded.
  plant "$role" "${EVIL[$role]}" "$role" "$(sha256sum <<<"not this object" | cut -d' ' -f1)"
  rebuild_sim "$role"
  check "$role: a planted law.so with a constructor and a wrong hash is rebuilt, never run" exit_is 0 \
    --and stderr_has "hofa: rebuilding the cached law (the object does not match its recorded SHA-256)" \
    --and absent "$marker" --and entry_whole "$role" "$entry"
}

# ---------------------------------------------------------------------------------------------
# 2. No symbolic link is followed in the cache.

check_links() {
  local role=$1
  local entry=${ENTRY[$role]} home=${DIR[$role]}

  # law.so -> a copy of the real object elsewhere, whose hash the entry records.
  local real=$home/real-law.so
  cp "$entry/law.so" "$real"
  cp "$real" "$WORK/log/real-law.so"
  own "$role" "$real"
  rm "$entry/law.so"
  ln -s "$real" "$entry/law.so"
  own "$role" "$entry/law.so"
  rebuild_sim "$role"
  check "$role: a law.so that is a symbolic link is rebuilt" exit_is 0 \
    --and stderr_has "hofa: rebuilding the cached law (law.so is a symbolic link)" \
    --and entry_whole "$role" "$entry" --and same_bytes "$real" "$WORK/log/real-law.so"

  # The entry itself -> a copy of it elsewhere.
  local real_entry=$home/real-entry
  cp -a "$entry" "$real_entry"
  local before
  before=$(cd "$real_entry" && sha256sum ./*)
  rm -rf "$entry"
  ln -s "$real_entry" "$entry"
  own "$role" "$entry"
  rebuild_sim "$role"
  check "$role: a cache entry that is a symbolic link is replaced, its target untouched" exit_is 0 \
    --and stderr_has "hofa: rebuilding the cached law (the entry is not a directory)" \
    --and entry_whole "$role" "$entry" \
    --and nothing "$([[ -L $entry ]] && echo "$entry is still a link")" \
    --and nothing "$([[ $before == "$(cd "$real_entry" && sha256sum ./*)" ]] || echo "$real_entry changed")"

  # The cache directory -> the real one.
  ln -s "${CACHE[$role]}" "$home/cache-link"
  own "$role" "$home/cache-link"
  run_hofa "$role" "HOFA_CACHE_DIR=$home/cache-link" sim "$SPEC" --duration 0.1
  check "$role: a cache directory that is a symbolic link is refused" exit_is 1 \
    --and stderr_has "$home/cache-link: error: the law cache directory is a symbolic link"

  # A link of one's own above the cache is resolved once: the law is used at the real path, so
  # whoever could re-point the link later changes nothing.
  ln -s "$(dirname "${CACHE[$role]}")" "$home/parent-link"
  own "$role" "$home/parent-link"
  run_hofa "$role" "HOFA_CACHE_DIR=$home/parent-link/$(basename "${CACHE[$role]}")" sim "$SPEC" --duration 0.1
  check "$role: a link of one's own above the cache is used by its real path" exit_is 0 \
    --and stderr_has "hofa: law from cache ${CACHE[$role]}/"
  # A link of another user's above the cache (they could re-point it mid-run) is refused; root's
  # links are trusted like root's directories.
  if ((IS_ROOT)) && [[ $role == root ]]; then
    local other
    other=$(other_of "$role")
    ln -s "$(dirname "${CACHE[$role]}")" "$home/foreign-link"
    own "$other" "$home/foreign-link"
    run_hofa "$role" "HOFA_CACHE_DIR=$home/foreign-link/$(basename "${CACHE[$role]}")" sim "$SPEC" --duration 0.1
    check "$role: a link of another user's above the cache is refused" exit_is 1 \
      --and stderr_has "error: the law cache path goes through $home/foreign-link, a link of another user's"
  else
    skipped "$role: a link of another user's above the cache"
  fi
}

# ---------------------------------------------------------------------------------------------
# 3. Concurrent runs, and compilers given with arguments.

check_concurrency() {
  local role=$1
  local home=${DIR[$role]}
  local cache=$home/concurrent-cache
  local -a pids=() codes=()
  local i
  for i in 1 2 3 4; do
    as_argv "$role" "HOFA_CACHE_DIR=$cache" "CXX=$WORK/bin/slow-c++" timeout -s KILL 120 "$BIN" sim "$SPEC" --duration 0.1
    (cd "$home" && exec "${CMD[@]}") >"$WORK/log/concurrent-$i.out" 2>"$WORK/log/concurrent-$i.err" </dev/null &
    pids+=($!)
  done
  BACKGROUND+=("${pids[@]}")
  for i in 0 1 2 3; do
    wait "${pids[$i]}"
    codes+=($?)
  done
  BACKGROUND=()
  local problems="" compiled=0 entries
  for i in 1 2 3 4; do
    [[ ${codes[$((i - 1))]} -eq 0 ]] ||
      problems+="run $i: exit status ${codes[$((i - 1))]}: $(tail -n 3 "$WORK/log/concurrent-$i.err")"$'\n'
    [[ -s $WORK/log/concurrent-$i.out ]] || problems+="run $i: no table on stdout"$'\n'
    cmp -s "$WORK/log/concurrent-1.out" "$WORK/log/concurrent-$i.out" || problems+="run $i: stdout differs from run 1's"$'\n'
    grep -qF "hofa: compiled law" "$WORK/log/concurrent-$i.err" && compiled=$((compiled + 1))
  done
  ((compiled >= 2)) || problems+="only $compiled of the 4 runs compiled: they did not overlap"$'\n'
  entries=$(find "$cache" -mindepth 1 -maxdepth 1 -name 'planar_quadrotor-*' 2>/dev/null)
  check "$role: 4 simultaneous runs on an empty cache ($compiled compiling at once) all succeed alike" \
    nothing "$problems" --and holds_only "$cache" objects "$(basename "${entries:-none}")" \
    --and entry_whole "$role" "${entries:-none}"

  run_hofa "$role" "HOFA_CACHE_DIR=$cache" "CXX=$WORK/bin/slow-c++" sim "$SPEC" --duration 0.1
  check "$role: a 5th run with the same compiler takes the law from the cache" exit_is 0 --and stderr_has "hofa: law from cache" \
    --and same_bytes "$OUT_FILE" "$WORK/log/concurrent-1.out"

  run_hofa "$role" "HOFA_CACHE_DIR=$home/cache-g" "CXX=c++ -g" sim "$SPEC" --duration 0.1
  check "$role: CXX='c++ -g' (a compiler with an argument) works" exit_is 0 --and stderr_has "hofa: compiled law"

  run_hofa "$role" "HOFA_CACHE_DIR=$home/cache-quote" "CXX=c++ '-DX=1" sim "$SPEC" --duration 0.1
  # A failed compile publishes nothing and leaves no staging (objects/ holds the cached units).
  local quote_ok="" published=(objects)
  if [[ $RC -eq 0 ]]; then
    published+=("$(basename "${ENTRY[$role]}")")
  elif ! grep -qF "compiling the law failed" "$ERR_FILE"; then
    quote_ok="exit status $RC without 'compiling the law failed'"
  fi
  check "$role: CXX with a quote runs no shell (it works or the compile fails)" nothing "$quote_ok" \
    --and stderr_lacks "Unterminated quoted string" --and stderr_lacks "Syntax error" \
    --and holds_only "$home/cache-quote" "${published[@]}"

  local shell_marker=$home/shell-ran
  run_hofa "$role" "HOFA_CACHE_DIR=$home/cache-semicolon" "CXX=c++ -g;touch $shell_marker" sim "$SPEC" --duration 0.1
  check "$role: CXX='c++ -g;touch M' runs no shell" absent "$shell_marker" \
    --and nothing "$([[ $RC -eq 0 ]] || grep -qF "compiling the law failed" "$ERR_FILE" || echo "exit status $RC")"
}

# ---------------------------------------------------------------------------------------------
# 4. A damaged entry is rebuilt, never loaded (a truncated object used to end in SIGBUS).

check_damaged() {
  local role=$1
  local entry=${ENTRY[$role]}
  local good=$WORK/log/good-law-$role.so
  cp "$entry/law.so" "$good"

  # Each round breaks the (good) entry one way, the recorded hash staying the good object's.
  local how what why
  for how in truncated garbage empty no-hash; do
    case $how in
      truncated)
        truncate -s 1000 "$entry/law.so"
        what="a law.so truncated to 1000 bytes" why="the object does not match its recorded SHA-256" ;;
      garbage)
        head -c "$(stat -c %s "$good")" /dev/urandom >"$entry/law.so"
        what="a law.so of random bytes" why="the object does not match its recorded SHA-256" ;;
      empty)
        : >"$entry/law.so"
        what="an empty law.so" why="the object is empty" ;;
      no-hash)
        rm "$entry/law.so.sha256"
        what="a missing law.so.sha256" why="law.so.sha256 is missing" ;;
    esac
    rebuild_sim "$role"
    check "$role: $what is rebuilt, never loaded ($why)" exit_is 0 \
      --and stderr_has "hofa: rebuilding the cached law ($why)" --and entry_whole "$role" "$entry"
  done
}

# ---------------------------------------------------------------------------------------------
# 5. Spec text reaches gnuplot as text.

check_gnuplot() {
  local role=$1
  local home=${DIR[$role]}
  local spec=$INJECTION_SPEC long=$LONG_UNIT_SPEC newline=$NEWLINE_UNIT_SPEC
  local plot=$home/plot
  as "$role" mkdir "$plot"
  CWD=$plot run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$spec" --duration 0.1 --plot out.png
  check "$role: a gnuplot command in a unit is a label: no marker, a valid PNG" exit_is 0 \
    --and absent "$plot/PWNED" "$plot/PWNED2" "$home/PWNED" "$home/PWNED2" --and is_png "$plot/out.png"

  CWD=$plot run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$APOSTROPHE_UNIT_SPEC" --duration 0.1 --plot q.png
  check "$role: a unit with an apostrophe is refused as a spec error" exit_is 1 \
    --and stderr_has "a unit must be printable text of at most 32 characters on one line, without '" \
    --and absent "$plot/PWNED" "$plot/q.png"

  CWD=$plot run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$long" --duration 0.1 --plot long.png
  check "$role: a unit over 32 characters is refused as a spec error" exit_is 1 \
    --and stderr_has "a unit must be printable text of at most 32 characters on one line" \
    --and absent "$plot/PWNED" "$plot/PWNED2" "$plot/long.png"

  CWD=$plot run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$newline" --duration 0.1 --plot newline.png
  check "$role: a unit with a line break is refused as a spec error" exit_is 1 \
    --and stderr_has "$newline:" --and stderr_has "a unit must be printable text of at most 32 characters on one line" \
    --and absent "$plot/PWNED" "$plot/newline.png"
}

# ---------------------------------------------------------------------------------------------
# 6. A full disk is an error, and leaves no partial file.

check_full_disk() {
  local role=$1
  if ((!IS_ROOT)); then
    skipped "$role: writing onto a full file system (mounts a tmpfs)"
    return
  fi
  local full=${DIR[$role]}/full
  mkdir "$full"
  if ! mount -t tmpfs -o "size=64k,mode=0700,uid=${UID_OF[$role]},gid=${GID_OF[$role]}" tmpfs "$full"; then
    check "$role: mount a 64k tmpfs" nothing "mount -t tmpfs -o size=64k tmpfs $full failed"
    return
  fi
  MOUNTS+=("$full")

  # 10 s at 1 kHz is some 2 MB of CSV.
  run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$SPEC" --duration 10 --csv "$full/out.csv"
  check "$role: --csv onto a full disk fails and leaves no partial file" exit_fails \
    --and stderr_has "$full/out.csv: error: cannot write" --and holds_only "$full"

  dd if=/dev/zero of="$full/fill" bs=4k 2>/dev/null  # until the disk is full
  seed_sim "$role" --json "$full/out.json"
  check "$role: --json onto a full disk fails and leaves no partial file" exit_fails \
    --and stderr_has "$full/out.json: error: cannot write" --and holds_only "$full" fill
  seed_sim "$role" --plot "$full/out.png"
  check "$role: --plot onto a full disk fails and leaves no partial file" exit_fails \
    --and stderr_has "$full/out.png: error: cannot write" --and holds_only "$full" fill

  rm "$full/fill"
  seed_sim "$role" --json "$full/out.json"
  check "$role: --json onto the same disk with room succeeds" exit_is 0 \
    --and nothing "$(grep -qF '"model": "planar_quadrotor"' "$full/out.json" || echo "$full/out.json lacks the model")"
  umount "$full"
}

# ---------------------------------------------------------------------------------------------
# 7. Devices, FIFOs, links and stdout as outputs.

dev_null_intact() {
  [[ -c /dev/null && $(stat -c %t:%T /dev/null) == 1:3 ]] && return 0
  echo "/dev/null is no longer the null device: $(ls -l /dev/null)"
  if ((IS_ROOT)); then rm -f /dev/null && mknod -m 0666 /dev/null c 1 3 && echo "(restored)"; fi
  return 1
}

check_special_files() {
  local role=$1
  local home=${DIR[$role]}

  seed_sim "$role" --json /dev/null
  check "$role: --json /dev/null leaves /dev/null the null device" exit_is 0 --and dev_null_intact

  local fifo=$home/fifo got=$WORK/log/fifo-$role.json
  as "$role" mkfifo -m 0600 "$fifo"
  timeout 60 cat "$fifo" >"$got" &
  local reader=$!
  BACKGROUND+=("$reader")
  seed_sim "$role" --json "$fifo"
  local i
  for i in $(seq 50); do kill -0 "$reader" 2>/dev/null || break; sleep 0.1; done
  kill "$reader" 2>/dev/null
  wait "$reader" 2>/dev/null
  BACKGROUND=()
  check "$role: --json onto a FIFO writes the JSON into it" exit_is 0 \
    --and nothing "$(grep -qF '"model": "planar_quadrotor"' "$got" && [[ $(tail -c 2 "$got") == "}" ]] || echo "the FIFO gave: $(head -c 200 "$got")")" \
    --and nothing "$([[ -p $fifo ]] || echo "$fifo is no longer a FIFO")"

  local target=$home/link-target link=$home/json-link
  as "$role" sh -c 'echo precious >"$1"' sh "$target"
  as "$role" ln -s "$target" "$link"
  seed_sim "$role" --json "$link"
  check "$role: --json onto a symbolic link is refused, its target untouched" exit_fails \
    --and stderr_has "$link: error: cannot write: it is a symbolic link" \
    --and nothing "$([[ $(cat "$target") == precious ]] || echo "$target changed: $(head -c 100 "$target")")" \
    --and nothing "$([[ -L $link ]] || echo "$link is no longer a link")"

  as "$role" ln -s "$home/nowhere" "$home/dangling"
  seed_sim "$role" --json "$home/dangling"
  check "$role: --json onto a dangling symbolic link is refused and creates nothing" exit_fails \
    --and stderr_has "it is a symbolic link" --and absent "$home/nowhere"

  local stdout_dir=$home/stdout-dir
  as "$role" mkdir "$stdout_dir"
  CWD=$stdout_dir run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$SPEC" --duration 0.1 --csv -
  check "$role: --csv - writes the CSV to stdout, no file named -" exit_is 0 \
    --and nothing "$(grep -q '^t,x,z,theta' "$OUT_FILE" && [[ $(grep -c '^[0-9]' "$OUT_FILE") -ge 100 ]] || echo "no CSV on stdout: $(head -c 300 "$OUT_FILE")")" \
    --and holds_only "$stdout_dir"
}

# ---------------------------------------------------------------------------------------------
# 8. A killed `hofa derive` leaves the previous output or the new one, never a part.

check_derive_killed() {
  local role=$1
  local home=${DIR[$role]}
  local out=$home/derived
  local generated=$out/planar_quadrotor
  run_hofa "$role" derive "$SPEC" -o "$out"
  check "$role: hofa derive writes the committed header" exit_is 0 \
    --and same_bytes "$generated/planar_quadrotor.h" "$COMMITTED_HEADER"
  # What every run writes (the committed header, unless the binary and the tree disagree, which
  # the check above reports): after each kill the directory must hold exactly this.
  local whole=$WORK/log/derived-$role.h
  cp "$generated/planar_quadrotor.h" "$whole" 2>/dev/null || cp "$COMMITTED_HEADER" "$whole"

  local round pid status killed=0 problems=""
  for round in $(seq 20); do
    as_argv "$role" "$BIN" derive "$SPEC" -o "$out"
    (cd "$home" && exec "${CMD[@]}") >/dev/null 2>&1 &
    pid=$!
    sleep "0.0$(printf %02d $((RANDOM % 51)))"
    kill -9 "$pid" 2>/dev/null
    { wait "$pid"; } 2>/dev/null
    status=$?
    [[ $status -eq 137 ]] && killed=$((killed + 1))
    if [[ ! -d $generated || -L $generated ]]; then
      problems+="round $round (exit $status): $generated is missing"$'\n'
    elif ! cmp -s "$generated/planar_quadrotor.h" "$whole"; then
      problems+="round $round (exit $status): $generated/planar_quadrotor.h is not the whole header: $(cmp "$generated/planar_quadrotor.h" "$whole" 2>&1 | head -n 1)"$'\n'
    fi
  done
  check "$role: hofa derive killed at random points ($killed of 20 mid-run) leaves a whole header" nothing "$problems"

  # Besides those the kills left, the staging directory of a run that is over (its lock free),
  # which must go, and one of a run that still works, which must stay: its lock is held by a
  # process in a PID namespace of its own where one can be made (a container, a host sharing the
  # directory), whose PID means nothing here.
  local left holder lock=$out/.planar_quadrotor.staging-Live00.lock tries=0
  left=$(find "$out" -mindepth 1 -maxdepth 1 -name '.planar_quadrotor.staging-*' | wc -l)
  as "$role" mkdir "$out/.planar_quadrotor.staging-Over00" "$out/.planar_quadrotor.staging-Live00"
  as "$role" touch "$out/.planar_quadrotor.staging-Over00/planar_quadrotor.h" "$out/.planar_quadrotor.staging-Over00.lock" \
    "$lock"
  local hold=(flock "$lock" sleep 30)
  if [[ $role == root ]] && unshare --pid --fork true 2>/dev/null; then hold=(unshare --pid --fork "${hold[@]}"); fi
  as_argv "$role" "${hold[@]}"
  (cd "$home" && exec "${CMD[@]}") >/dev/null 2>&1 &
  holder=$!
  BACKGROUND+=("$holder")
  while flock -n "$lock" true && ((tries++ < 200)); do sleep 0.05; done
  run_hofa "$role" derive "$SPEC" -o "$out"
  check "$role: the next hofa derive removes the staging directories of runs that are over ($left left by the kills), not a live one's" \
    exit_is 0 --and holds_only "$out" planar_quadrotor .planar_quadrotor.staging-Live00 .planar_quadrotor.staging-Live00.lock \
    --and same_bytes "$generated/planar_quadrotor.h" "$whole"
  kill "$holder" 2>/dev/null
}

# ---------------------------------------------------------------------------------------------
# 9. Nothing of the user's is replaced: hofa derive's directory, the outputs, the compiler's law.

check_nothing_replaced() {
  local role=$1
  local home=${DIR[$role]}
  local src_spec=$WORK/spec/src.yaml zero_spec=$WORK/spec/zero.yaml
  sed 's/^name: planar_quadrotor/name: src/' "$SPEC" >"$src_spec"
  sed 's/^name: planar_quadrotor/name: zero/' "$SPEC" >"$zero_spec"
  chmod 0644 "$src_spec" "$zero_spec"

  local project=$home/project
  as "$role" mkdir -p "$project/src/.git"
  as "$role" sh -c 'echo "int main() {}" >"$1"' sh "$project/src/main.cc"
  run_hofa "$role" derive "$src_spec" -o "$project"
  check "$role: hofa derive -o refuses a user's directory of the model's name, and keeps it" exit_is 1 \
    --and stderr_has "$project/src: error: hofa derive replaces only a directory it wrote, and this holds" \
    --and holds_only "$project/src" .git main.cc

  if ((IS_ROOT)) && [[ $role == root ]]; then
    local devices=$home/devices
    mkdir "$devices"
    mknod -m 0666 "$devices/zero" c 1 5
    run_hofa "$role" derive "$zero_spec" -o "$devices"
    check "$role: hofa derive -o refuses a device node of the model's name, and keeps it" exit_is 1 \
      --and stderr_has "$devices/zero: error: hofa derive replaces only a directory it wrote, and this is not a directory" \
      --and nothing "$([[ -c $devices/zero && $(stat -c %t:%T "$devices/zero") == 1:5 ]] || echo "$devices/zero changed")"
  else
    skipped "$role: a device node where hofa derive would write"
  fi

  local mine=$home/mine.yaml
  as "$role" cp "$SPEC" "$mine"
  run_hofa "$role" "HOFA_CACHE_DIR=${CACHE[$role]}" sim "$mine" --duration 0.1 --json "$mine"
  check "$role: --json naming the spec is refused, the spec kept" exit_is 1 \
    --and stderr_has "$mine: error: --json names the spec, an input of the command" --and same_bytes "$mine" "$SPEC"
  seed_sim "$role" --csv "$home/both" --json "$home/both"
  check "$role: --csv and --json of one file are refused before any work" exit_is 1 \
    --and stderr_has "$home/both: error: --csv and --json name the same file" --and absent "$home/both"

  # A law built by another compiler (flags included) is never served.
  local cache=$home/compiler-cache
  run_hofa "$role" "HOFA_CACHE_DIR=$cache" "CXX=c++ -ffast-math" sim "$SPEC" --duration 0.1
  run_hofa "$role" "HOFA_CACHE_DIR=$cache" sim "$SPEC" --duration 0.1
  check "$role: a law compiled with CXX='c++ -ffast-math' is not the plain compiler's" exit_is 0 \
    --and stderr_has "hofa: compiled law" --and stderr_lacks "law from cache"

  # SIGTERM while the fused law compiles leaves no compiler and no staging directory.
  local fused=$home/fused-cache pid tries=0 staging="" rigid=$WORK/spec/rigid.yaml
  install -m 0644 "$SOURCE_DIR/models/quadrotor_6dof_rigid.yaml" "$rigid"
  as_argv "$role" "HOFA_CACHE_DIR=$fused" "$BIN" sweep "$rigid" --trials 2000
  (cd "$home" && exec "${CMD[@]}") >/dev/null 2>&1 &
  pid=$!
  BACKGROUND+=("$pid")
  while [[ -z $staging ]] && ((tries++ < 600)); do
    staging=$(find "$fused" -maxdepth 1 -name '.law.staging-*' -type d 2>/dev/null | head -n 1)
    [[ -n $staging && -e $staging/plugin.cc ]] || { staging=""; sleep 0.05; }
  done
  sleep 0.5
  kill -TERM "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  sleep 0.2
  check "$role: SIGTERM during the compile leaves no compiler and no staging" \
    nothing "$([[ -n $staging ]] || echo "the compile never started")" \
    --and nothing "$(pgrep -f "${staging:-never-started}" >/dev/null && echo "a compiler of $staging still runs")" \
    --and nothing "$(find "$fused" -maxdepth 1 -name '.law.staging-*' | head -n 3)"
}

# ---------------------------------------------------------------------------------------------
# 9. An MJCF bundle's devices, FIFOs and include chains end in an error, never a hang or a crash.

# mjcf_bundle ROLE NAME EDIT: a directory of ROLE's with the seed's spec and its MJCF model with
# the sed expression EDIT applied; its path in BUNDLE.
mjcf_bundle() {
  BUNDLE=${DIR[$1]}/mjcf-$2
  as "$1" mkdir "$BUNDLE"
  as "$1" cp "$SPEC" "$BUNDLE/bad.yaml"
  as "$1" sh -c 'sed "$1" "$2" >"$3"' sh "$3" "$MJCF" "$BUNDLE/planar_quadrotor.xml"
}

check_mjcf() {
  local role=$1
  local mesh='s|<worldbody>|<asset><mesh name="m" file="m.obj"/></asset><worldbody>|'
  mjcf_bundle "$role" zero "$mesh"
  as "$role" ln -s /dev/zero "$BUNDLE/m.obj"
  CWD=$BUNDLE run_hofa "$role" check bad.yaml --plant mujoco
  check "$role: an MJCF mesh that is a link to /dev/zero is refused" exit_is 1 \
    --and stderr_has "the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a character device, not a regular file"

  mjcf_bundle "$role" fifo "$mesh"
  as "$role" mkfifo -m 0600 "$BUNDLE/m.obj"
  CWD=$BUNDLE run_hofa "$role" check bad.yaml --plant mujoco
  check "$role: an MJCF mesh that is a FIFO is refused without blocking" exit_is 1 \
    --and stderr_has "the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a FIFO, not a regular file"

  mjcf_bundle "$role" includes 's|<worldbody>|<include file="i1.xml"/><worldbody>|'
  as "$role" sh -c 'for k in $(seq 4999); do echo "<mujoco><include file=\"i$((k + 1)).xml\"/></mujoco>" >"$1/i$k.xml"; done
    echo "<mujoco/>" >"$1/i5000.xml"' sh "$BUNDLE"
  CWD=$BUNDLE run_hofa "$role" check bad.yaml --plant mujoco
  check "$role: a chain of 5000 MJCF includes is refused, hofa does not crash" exit_is 1 \
    --and stderr_has "includes 'i11.xml' more than 10 files deep"
}

# ---------------------------------------------------------------------------------------------
# 10. Nothing unbounded: a shard that is a device or a FIFO, an alias bomb, a NaN budget.

check_unbounded() {
  local role=$1
  local home=${DIR[$role]}
  run_hofa "$role" sweep merge /dev/zero
  check "$role: hofa sweep merge /dev/zero is refused unread" exit_is 1 \
    --and stderr_has "/dev/zero: error: the shard's records must be a regular file, not a character device"
  local fifo=$home/shard.fifo
  as "$role" mkfifo -m 0600 "$fifo"
  run_hofa "$role" sweep merge "$fifo"
  check "$role: a FIFO as a shard is refused without blocking" exit_is 1 \
    --and stderr_has "$fifo: error: the shard's records must be a regular file, not a FIFO"

  local bomb=$home/bomb.yaml level k
  {
    echo "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"
    for level in 1 2 3 4 5 6 7 8 9; do
      printf 'a%d: &a%d [' "$level" "$level"
      for k in 0 1 2 3 4 5 6 7 8 9; do printf '%s*a%d' "$([[ $k -eq 0 ]] || echo ', ')" $((level - 1)); done
      echo "]"
    done
    cat "$SPEC"
  } >"$WORK/log/bomb.yaml"
  install -m 0644 "$WORK/log/bomb.yaml" "$bomb"
  run_hofa "$role" check "$bomb"
  check "$role: a YAML alias bomb is refused at once, not walked" exit_is 1 \
    --and stderr_has "$bomb:1:5: error: a YAML anchor (&a0): a spec writes each value out where it is used"
  run_hofa "$role" check "$SPEC" --time-limit nan
  check "$role: --time-limit nan is refused, not a budget switched off" exit_is 1 \
    --and stderr_has "error: --time-limit must be a positive finite number of seconds, at most 1e+06, got nan"
}

# ---------------------------------------------------------------------------------------------

if ((!IS_ROOT)); then
  echo "# not run as root: the checks run as $(id -un) only; the root-only parts are skipped, which fails the suite unless HOFA_SECURITY_UNPRIVILEGED=1"
else
  echo "# running every check as root and as the unprivileged user $SEC_USER (uid ${UID_OF[user]})"
fi
for role in "${ROLES[@]}"; do
  if prepare "$role"; then  # the checks of a warm cache need its entry
    check_foreign "$role"
    check_links "$role"
    check_concurrency "$role"
    check_damaged "$role"
    check_gnuplot "$role"
  else
    echo "FAIL: $role: no cache entry was prepared, so the checks of the law cache could not run"
    FAILED=$((FAILED + 1))
  fi
  check_full_disk "$role"
  check_special_files "$role"
  check_derive_killed "$role"
  check_nothing_replaced "$role"
  check_mjcf "$role"
  check_unbounded "$role"
done

awk -v start="$STARTED" -v end="$(date +%s.%N)" 'BEGIN { printf "# wall time: %.1f s\n", end - start }'
echo "$PASSED passed, $FAILED failed, $SKIPPED skipped"
if ((SKIPPED > 0)) && [[ ${HOFA_SECURITY_UNPRIVILEGED:-} != 1 ]]; then
  echo "FAIL: $SKIPPED parts need root: run the suite as root (as CI does), or set HOFA_SECURITY_UNPRIVILEGED=1 to accept the unprivileged half"
  exit 1
fi
((FAILED == 0))
