#!/bin/sh
# The browser tests (the exported page, the notebook widget) drive Debian's chromium through
# Playwright. Installs it only as root on Debian/Ubuntu; elsewhere those tests are skipped.
command -v chromium >/dev/null 2>&1 && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "ensure-chromium: installing chromium"
    export DEBIAN_FRONTEND=noninteractive
    (apt-get install -y -qq chromium >/dev/null 2>&1 || (apt-get update -qq && apt-get install -y -qq chromium >/dev/null))
    exit $?
fi
echo "ensure-chromium: chromium not found; the browser tests will be skipped"
exit 0
