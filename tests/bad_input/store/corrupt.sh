#!/usr/bin/env bash
# corrupt.sh — setup of the store cases: damages fo.sqlite in one way
# (random bytes over a page: make_damaged_page.lua). Needs the sqlite3 shell.
#   corrupt.sh root TABLE      8 bytes over the b-tree header of TABLE's root page
#   corrupt.sh truncate        the file cut to half its size
#   corrupt.sh sql 'SQL'       an SQL edit (dropped tables, mangled values)
#   corrupt.sh foreign         replaces it by someone else's database
#   corrupt.sh text            replaces it by a text file
#   corrupt.sh empty           replaces it by an empty file
set -euo pipefail
db=fo.sqlite
[ -f "$db-wal" ] && { echo "corrupt.sh: $db-wal exists: the store was not checkpointed" >&2; exit 1; }
q() { sqlite3 -batch "$db" "$1"; }
case "$1" in
  root)
    page=$(q "SELECT rootpage FROM sqlite_master WHERE name = '$2'")
    size=$(q "PRAGMA page_size")
    printf '\xff\xff\xff\xff\xff\xff\xff\xff' | dd of="$db" bs=1 seek=$(((page - 1) * size)) conv=notrunc status=none ;;
  truncate) truncate -s $(($(stat -c %s "$db") / 2)) "$db" ;;
  sql) q "$2" ;;
  foreign) rm -f "$db"; q "CREATE TABLE customers(id INTEGER PRIMARY KEY, name TEXT); INSERT INTO customers(name) VALUES('Ada')" ;;
  text) printf 'this is not a database\n' > "$db" ;;
  empty) : > "$db" ;;
  *) echo "corrupt.sh: unknown damage '$1'" >&2; exit 1 ;;
esac
