#!/bin/sh
# Make sure a Vulkan driver is present on Linux. wgpu needs one; on a machine without a GPU,
# Mesa's lavapipe (package mesa-vulkan-drivers) is a conformant software driver.
# Installs it only as root on Debian/Ubuntu; elsewhere prints what to do. macOS and Windows use
# Metal / DX12 and need nothing here.
[ "$(uname -s)" = "Linux" ] || exit 0
for d in /usr/share/vulkan/icd.d /etc/vulkan/icd.d /usr/local/share/vulkan/icd.d; do
    if ls "$d"/*.json >/dev/null 2>&1 && ldconfig -p 2>/dev/null | grep -q libvulkan.so.1; then
        exit 0
    fi
done
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "ensure-vulkan: no Vulkan driver found; installing mesa-vulkan-drivers (lavapipe)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
    exit $?
fi
echo "ensure-vulkan: no Vulkan driver found. Install your GPU's Vulkan driver, or Mesa's software"
echo "driver: sudo apt-get install mesa-vulkan-drivers   (Debian/Ubuntu)"
exit 0
