#!/bin/sh
# The viewer's window tests need an X server without a screen (Xvfb) and xwd to photograph it.
# Installs them only as root on Debian/Ubuntu; elsewhere the window tests are skipped.
command -v Xvfb >/dev/null 2>&1 && command -v xwd >/dev/null 2>&1 && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "ensure-xvfb: installing xvfb and x11-apps"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq xvfb x11-apps >/dev/null
    exit $?
fi
echo "ensure-xvfb: Xvfb not found; the window tests will be skipped"
exit 0
