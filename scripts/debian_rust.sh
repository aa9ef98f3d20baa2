# Sourced by the cross-toolchain setup scripts (after apt_install.sh): `install_debian_rust`
# installs, when missing, Debian's Rust toolchain with the std sources (rustc-web, cargo-web,
# rust-web-src, Rust 1.96, from the bookworm-security suite). rustup cannot add targets here, but
# this toolchain can build std for any target it knows from its sources (-Zbuild-std); the
# suite is added only if no apt source lists it.

# The std sources Debian ships with rust-web-src (what -Zbuild-std compiles).
debian_rust_src=/usr/lib/rustlib/src/rust/library

install_debian_rust() {
    if [ -x /usr/bin/rustc ] && [ -x /usr/bin/cargo ] && [ -d "$debian_rust_src" ]; then
        return 0
    fi
    if ! grep -qsE '^[^#]*bookworm-security' /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; then
        echo "install_debian_rust: adding the bookworm-security apt suite"
        printf '%s\n' 'Types: deb' 'URIs: http://deb.debian.org/debian-security' \
            'Suites: bookworm-security' 'Components: main' \
            'Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg' |
            "${sudo_cmd[@]}" tee /etc/apt/sources.list.d/bookworm-security.sources >/dev/null
        apt_updated=false
    fi
    echo "install_debian_rust: installing rustc-web cargo-web rust-web-src (bookworm-security)"
    apt_install -t bookworm-security rustc-web cargo-web rust-web-src
}
