#!/usr/bin/env bash
# test_repl.sh — drives the real REPL through a terminal (tmux send-keys /
# capture-pane): expression printing, multi-line statements, tab completion,
# completion of a data set's channels and a facility's fields, help() and
# its pager for long entries, print(fo) with every field, Ctrl-C (interrupting a computation, cancelling a line) with the
# session intact, errors, and history persisted across sessions.
# A private tmux server (-L) and HOME/DYNSTAB_HISTORY in the work folder
# keep it away from the user's own; every wait is bounded.
set -u
DYN=${DYNSTAB:?DYNSTAB must name the dynstab binary}
command -v tmux >/dev/null || { echo "tmux is not installed (tools/setup-deps.sh installs it)"; exit 1; }

work=$(pwd)/repl-work
rm -rf "$work"
mkdir -p "$work"
hist=$work/history
# A pager that marks what it was given, so the test sees which text went
# through it (and needs no particular pager installed).
pager=$work/pager.sh
printf '#!/bin/sh\nsed "s/^/paged| /"\n' >"$pager"
chmod +x "$pager"
T="tmux -L dynstab-test-$$"
cleanup() { $T kill-server 2>/dev/null || true; }
trap cleanup EXIT
# the poll ends as soon as the text appears, so a generous limit costs
# nothing when the test passes and spares it on a loaded machine
timeout_s=${DYNSTAB_TEST_WAIT:-40}
pass=0
fail=0

screen() { $T capture-pane -p -J -t repl:0 -S -2000 2>/dev/null; }

# wait_for MODE TEXT: poll the screen until it has TEXT (MODE "line": a
# whole line equal to TEXT, runs of blanks compared as one space, since the
# terminal expands tabs; "text": TEXT anywhere). Status 1 on time-out.
squeeze() { sed 's/[[:space:]][[:space:]]*/ /g; s/ $//'; }
wait_for() {
  local mode=$1 text=$2 i n=$((timeout_s * 10))
  [ "$mode" = line ] && text=$(printf '%s\n' "$text" | squeeze)
  # count modes compare numbers
  for ((i = 0; i < n; i++)); do
    if [ "$mode" = prompt_waiting ]; then
      # the last non-blank line is an empty prompt. Counting prompts at the
      # start of lines is not enough: keys typed while a statement still
      # runs are echoed by the terminal before the next prompt is drawn
      # ("twice(50)dynstab> twice(50)"), which hides that prompt from '^'.
      [ "$(screen | grep -v '^[[:space:]]*$' | tail -n 1 | squeeze)" = "dynstab>" ] && return 0
    elif [ "$mode" = count_cont ]; then
      # occurrences, not line starts, for the same reason
      [ "$(screen | grep -oF '      >> ' | wc -l)" -ge "$text" ] && return 0
    elif [ "$mode" = line ]; then
      screen | squeeze | grep -qxF -- "$text" && return 0
    else
      screen | grep -qF -- "$text" && return 0
    fi
    sleep 0.1
  done
  return 1
}

expect() { # expect DESCRIPTION MODE TEXT
  if wait_for "$2" "$3"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL: $1: the screen never showed '$3'. Screen:"
    screen | sed 's/^/    | /'
  fi
}

expect_absent() { # expect_absent DESCRIPTION TEXT (checked after a short settle)
  sleep 0.3
  if screen | grep -qF -- "$2"; then
    fail=$((fail + 1))
    echo "FAIL: $1: the screen shows '$2'"
  else
    pass=$((pass + 1))
  fi
}

type_line() { $T send-keys -t repl:0 -l "$1"; $T send-keys -t repl:0 Enter; }
type_text() { $T send-keys -t repl:0 -l "$1"; }
key() { $T send-keys -t repl:0 "$@"; }

start_session() {
  $T kill-session -t repl 2>/dev/null || true
  $T new-session -d -s repl -x 100 -y 50 \
    "env HOME='$work' DYNSTAB_HISTORY='$hist' PAGER='$pager' LANG=C.UTF-8 TERM=xterm '$DYN'; echo \"[dynstab exited with status \$?]\"; sleep 600"
  $T set-option -t repl remain-on-exit on >/dev/null
}

# ------------------------------------------------------------ session one
start_session
expect "banner" text "dynstab REPL"
expect "prompt" text "dynstab> "

type_line "40 + 2"
expect "a bare expression prints its value" line "42"
type_line '{ 1, 2, x = 10*deg, name = "run" }'
expect "tables print nested, numbers with sensible precision" line '{ 1, 2, name = "run", x = 0.1745329252 }'
type_line '"plain text"'
expect "a string prints as text" line "plain text"
type_line 'local a, b = 1, "two"; return a, b'
expect "several values print on one line" line $'1\ttwo'

type_line "function twice(v)"
expect "a continuation prompt for an unfinished statement" text "      >> "
type_line "  return 2 * v"
type_line "end"
type_line "twice(50)"
expect "a multi-line function definition works" line "100"

type_text "uni"
key Tab
type_text "to"
key Tab
type_line '3*deg, "deg")'
expect "completion of a global and of a field after '.'" text 'dynstab> units.to(3*deg, "deg")'
expect "the completed call ran" line "3.0"

type_line "help(units.to)"
expect "help(units.to) prints the reference entry" text "Converts an SI value to"
expect_absent "an entry that fits the screen is printed, not paged" "paged| "

type_line "help(facility.tdt_fo)"
expect "a long entry goes through \$PAGER" text "paged| facility.tdt_fo{...}"
expect "and the prompt is back after the pager" prompt_waiting "dynstab>"

# text typed before the next prompt is drawn would be echoed ahead of it
# ("d.aldynstab> pha" on a loaded machine): wait for the empty prompt first
type_line 'd = data.new{ t = { 0, 1 }, alpha = { 0, 0.5 }, beta = { 1, 2 } }'
expect "the data set is made" prompt_waiting "dynstab>"
type_text "d.al"
key Tab
expect "completion of a data set's channel after '.'" text "dynstab> d.alpha"
key Enter
expect "the completed channel reads" line "channel alpha (2 samples): 0 0.5"

type_line "fo = facility.tdt_fo{}"
expect "the facility is made" prompt_waiting "dynstab>"
type_text "fo.mod"
key Tab
expect "completion of a facility's field after '.'" text "dynstab> fo.mode"
key Enter
expect "fo.mode reads the option" line "motion"
type_line "print(fo)"
expect "print(fo) shows the mode" text 'mode = "motion"'
expect "print(fo) shows the gas" text 'gas = "air"'

# Keys typed after a Ctrl-C may overtake it (the terminal turns ^C into a
# signal at once; the REPL may not have read the keys before it yet), so
# each Ctrl-C waits for what it acts on to be on the screen, and the next
# keys wait for its effect, as a person would.
type_line "kept = 7"
type_line 'print("looping"); while true do end'
expect "the loop started" line "looping"
key C-c
expect "Ctrl-C interrupts a running computation" text "interrupted!"
expect "and gives a prompt" prompt_waiting "dynstab>"
type_line "kept * 11"
expect "the session survives the interrupt" line "77"

type_text "abc"
expect "typed text shows" text "dynstab> abc"
key C-c
expect "Ctrl-C at the prompt cancels the line" text "dynstab> abc^C"
expect "and gives a prompt" prompt_waiting "dynstab>"
type_line "kept + 1"
expect "the session survives Ctrl-C at the prompt" line "8"

type_line "for i = 1, 3 do"
expect "an unfinished statement" text "dynstab> for i = 1, 3 do"
expect "continues" count_cont 3
key C-c
expect "Ctrl-C abandons the unfinished statement" prompt_waiting "dynstab>"
type_line "kept + 2"
expect "the session survives it" line "9"

type_line 'error("oops")'
expect "a runtime error is reported" text "dynstab: stdin:1: oops"
type_line "kept + 3"
expect "the session survives an error" line "10"

type_line 'print("from history " .. 6*7)'
expect "print" line "from history 42"
key C-d
expect "Ctrl-D leaves with status 0" text "[dynstab exited with status 0]"

if grep -qF 'twice(50)' "$hist" 2>/dev/null; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: the history file $hist lacks 'twice(50)'"; fi

# ------------------------------------------------------------ session two
start_session
expect "second session" text "dynstab> "
key Up
sleep 0.2
key Enter
expect "history persists across sessions (Up recalls the last line)" line "from history 42"
type_line "kept"
expect "a new session starts fresh" line "nil"
key C-d
expect "second session ends" text "[dynstab exited with status 0]"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
