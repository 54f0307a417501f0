#!/bin/bash
# Checks the built manual pages: each renders with groff without a warning (-ww), and its .TH
# line carries the project's version and an ISO release date (both configured by
# packaging/CMakeLists.txt, so no page is left with a hand-written one).
# usage: man_check.sh VERSION PAGE.1.gz...
set -u
version=$1
shift
status=0
for page in "$@"; do
    bad=0
    th=$(zcat "$page" | grep -m1 '^\.TH')
    if ! [[ "$th" =~ \ \"[0-9]{4}-[0-9]{2}-[0-9]{2}\"\ \"beltnav\ ${version//./\\.}\" ]]; then
        echo "FAIL: $page: .TH line is '$th', want an ISO date and \"beltnav $version\""
        bad=1
    fi
    warnings=$(zcat "$page" | groff -man -ww -z -Tutf8 2>&1)
    if [ -n "$warnings" ]; then
        echo "FAIL: $page: groff warns:"
        echo "$warnings"
        bad=1
    fi
    if [ $bad -eq 0 ]; then echo "ok: $page"; else status=1; fi
done
exit $status
